#include "sw/mesh/gmsh_reader.hpp"

#include <algorithm>
#include <array>
#include <charconv>
#include <cmath>
#include <cstring>
#include <limits>

#include "sw/io/input_file.hpp"

namespace rheosim {

namespace {

struct TypeInfo {
  int type;
  int nodes;
  int dim;
  const char* name;
};

// Gmsh's element types up to the second-order ones (Gmsh's reference manual, "MSH file
// format"): node count, dimension and name.
constexpr std::array<TypeInfo, 19> kTypes{{
    {1, 2, 1, "2-node line"},           {2, 3, 2, "3-node triangle"},
    {3, 4, 2, "4-node quadrangle"},     {4, 4, 3, "4-node tetrahedron"},
    {5, 8, 3, "8-node hexahedron"},     {6, 6, 3, "6-node prism"},
    {7, 5, 3, "5-node pyramid"},        {8, 3, 1, "3-node line"},
    {9, 6, 2, "6-node triangle"},       {10, 9, 2, "9-node quadrangle"},
    {11, 10, 3, "10-node tetrahedron"}, {12, 27, 3, "27-node hexahedron"},
    {13, 18, 3, "18-node prism"},       {14, 14, 3, "14-node pyramid"},
    {15, 1, 0, "1-node point"},         {16, 8, 2, "8-node quadrangle"},
    {17, 20, 3, "20-node hexahedron"},  {18, 15, 3, "15-node prism"},
    {19, 13, 3, "13-node pyramid"},
}};

const TypeInfo* find_type(int type) {
  for (const TypeInfo& t : kTypes)
    if (t.type == type) return &t;
  return nullptr;
}

std::string quote(std::string_view text) {
  std::string out = "'";
  for (char c : text.substr(0, 40))
    out +=
        (static_cast<unsigned char>(c) < 0x20 || static_cast<unsigned char>(c) >= 0x7f) ? '?' : c;
  if (text.size() > 40) out += "...";
  return out + "'";
}

bool is_space(char c) {
  return c == ' ' || c == '\t' || c == '\n' || c == '\r' || c == '\f' || c == '\v';
}

// One pass over the bytes. In an ASCII file every value is a whitespace-separated token and a
// position is reported as a line; in a binary file the values of $Entities, $Nodes and
// $Elements are raw (int: 4 bytes, size_t: the header's data size, double: 8 bytes, in the
// writer's byte order, found from the int 1 after the header) and a position is a byte offset.
class Parser {
 public:
  Parser(std::string_view bytes, const std::string& file) : s_(bytes) { mesh_.file = file; }

  GmshMesh parse() {
    skip_space();
    const std::size_t first = pos_;
    if (word_or_end() != "$MeshFormat")
      fail(first, "expected $MeshFormat at the start of a .msh file");
    read_format();
    bool have_entities = false, have_nodes = false, have_elements = false, have_names = false;
    while (true) {
      skip_space();
      if (pos_ >= s_.size()) break;
      const std::size_t at = pos_;
      const std::string_view header = word_or_end();
      if (header.size() < 2 || header[0] != '$')
        fail(at, "expected a section header such as $Nodes, got " + quote(header));
      const std::string name(header.substr(1));
      auto once = [&](bool& seen) {
        if (seen) fail(at, "a second $" + name + " section");
        seen = true;
      };
      if (name == "MeshFormat") fail(at, "a second $MeshFormat section");
      if (name == "PhysicalNames") {
        once(have_names);
        read_physical_names();
      } else if (name == "Entities") {
        once(have_entities);
        begin_data();
        read_entities();
      } else if (name == "Nodes") {
        once(have_nodes);
        begin_data();
        read_nodes();
      } else if (name == "Elements") {
        once(have_elements);
        begin_data();
        read_elements();
      } else {
        skip_section(name, at);
        continue;
      }
      expect_end(name);
    }
    if (!have_nodes || !have_elements)
      fail(s_.size(), std::string("the file has no $") + (have_nodes ? "Elements" : "Nodes") +
                          " section (was it cut short, or not meshed?)");
    return std::move(mesh_);
  }

 private:
  std::string_view s_;
  std::size_t pos_ = 0;
  GmshMesh mesh_;
  bool binary_ = false;
  std::size_t size_bytes_ = 8;  // of a binary size_t
  bool swap_ = false;           // the writer's byte order is not ours

  std::string where(std::size_t at) const {
    at = std::min(at, s_.size());
    if (binary_) return "byte offset " + std::to_string(at);
    return "line " + std::to_string(1 + std::count(s_.begin(), s_.begin() + at, '\n'));
  }

  [[noreturn]] void fail(std::size_t at, const std::string& what) const {
    throw MeshFormatError(mesh_.file + ": " + where(at) + ": " + what);
  }

  void skip_space() {
    while (pos_ < s_.size() && is_space(s_[pos_]))
      ++pos_;
  }

  // Where the next value starts: past whitespace in text, here in binary data (where any byte
  // may be a value's).
  std::size_t mark() {
    if (!binary_) skip_space();
    return pos_;
  }

  // The next whitespace-delimited word ("" at the end of the file).
  std::string_view word_or_end() {
    skip_space();
    const std::size_t start = pos_;
    while (pos_ < s_.size() && !is_space(s_[pos_]))
      ++pos_;
    return s_.substr(start, pos_ - start);
  }

  std::string_view word(const std::string& what) {
    skip_space();
    if (pos_ >= s_.size()) fail(pos_, "expected " + what + ", got the end of the file");
    return word_or_end();
  }

  // Bytes left after the cursor.
  std::size_t left() const { return s_.size() - std::min(pos_, s_.size()); }

  // A count read from the file must fit in what is left of it, `min_bytes` each, before
  // anything is allocated for it.
  void check_count(std::uint64_t count, std::size_t min_bytes, std::size_t at,
                   const std::string& what) const {
    if (count > left() / std::max<std::size_t>(min_bytes, 1))
      fail(at, what + " " + std::to_string(count) + " cannot fit in the " + std::to_string(left()) +
                   " bytes left of the file");
  }

  template <typename T>
  T ascii_integer(const std::string& what) {
    const std::size_t at = mark();
    const std::string_view w = word(what);
    T value{};
    const auto [end, ec] = std::from_chars(w.data(), w.data() + w.size(), value);
    if (ec != std::errc() || end != w.data() + w.size())
      fail(at, "expected " + what + ", got " + quote(w));
    return value;
  }

  void need(std::size_t n, const std::string& what) const {
    if (left() < n)
      fail(pos_, "expected " + what + " (" + std::to_string(n) + " bytes), got the end of the " +
                     "file after " + std::to_string(left()) + " bytes");
  }

  std::uint64_t raw_unsigned(std::size_t n, const std::string& what) {
    need(n, what);
    unsigned char b[8];
    std::memcpy(b, s_.data() + pos_, n);
    pos_ += n;
    std::uint64_t v = 0;
    // Little endian unless the header's int 1 read as 0x01000000: independent of our own order.
    for (std::size_t i = 0; i < n; ++i) {
      const std::size_t k = swap_ ? n - 1 - i : i;
      v |= static_cast<std::uint64_t>(b[k]) << (8 * i);
    }
    return v;
  }

  // An int of the format: 4 bytes signed in binary.
  int read_int(const std::string& what) {
    if (!binary_) {
      const std::size_t at = mark();
      const std::int64_t v = ascii_integer<std::int64_t>(what + " (an integer)");
      if (v < std::numeric_limits<int>::min() || v > std::numeric_limits<int>::max())
        fail(at, what + " " + std::to_string(v) + " is out of the range of an int");
      return static_cast<int>(v);
    }
    const std::uint32_t u = static_cast<std::uint32_t>(raw_unsigned(4, what + " (an int)"));
    std::int32_t v;
    std::memcpy(&v, &u, 4);
    return v;
  }

  // A size_t of the format: the header's data size in binary.
  std::uint64_t read_size(const std::string& what) {
    if (!binary_) return ascii_integer<std::uint64_t>(what + " (an integer >= 0)");
    return raw_unsigned(size_bytes_, what + " (a size_t)");
  }

  double read_double(const std::string& what) {
    const std::size_t at = mark();
    double v = 0.0;
    if (!binary_) {
      const std::string_view w = word(what + " (a number)");
      const auto [end, ec] = std::from_chars(w.data(), w.data() + w.size(), v);
      if (ec != std::errc() || end != w.data() + w.size())
        fail(at, "expected " + what + " (a number), got " + quote(w));
    } else {
      const std::size_t start = pos_;
      const std::uint64_t u = raw_unsigned(8, what + " (a double)");
      std::memcpy(&v, &u, 8);
      if (!std::isfinite(v)) fail(start, what + " is not a finite number");
      return v;
    }
    if (!std::isfinite(v)) fail(at, what + " is not a finite number");
    return v;
  }

  // In a binary file the data starts right after the header's line break.
  void begin_data() {
    if (!binary_) return;
    if (pos_ < s_.size() && s_[pos_] == '\r') ++pos_;
    if (pos_ >= s_.size() || s_[pos_] != '\n')
      fail(pos_, "expected a line break after the section header");
    ++pos_;
  }

  void expect_end(const std::string& name) {
    skip_space();
    const std::size_t at = pos_;
    const std::string_view w = word_or_end();
    if (w != "$End" + name)
      fail(at, "expected $End" + name + ", got " +
                   (w.empty() ? std::string("the end of the file") : quote(w)));
  }

  void skip_section(const std::string& name, std::size_t at) {
    const std::string end = "$End" + name;
    const std::size_t found = s_.find(end, pos_);
    if (found == std::string_view::npos)
      fail(at, "section $" + name + " has no " + end + " (the file is cut short?)");
    pos_ = found + end.size();
  }

  void read_format() {
    const std::size_t at = mark();
    const std::string_view version = word("the format version, 4.1");
    if (version != "4.1")
      fail(at, "msh format version " + quote(version) +
                   " is not supported: this reader reads version 4.1 (write it with "
                   "gmsh -format msh41)");
    const std::size_t type_at = mark();
    const int file_type = ascii_integer<int>("the file type (0 ASCII, 1 binary)");
    if (file_type != 0 && file_type != 1)
      fail(type_at, "file type must be 0 (ASCII) or 1 (binary), got " + std::to_string(file_type));
    const std::size_t size_at = mark();
    const int data_size = ascii_integer<int>("the data size (bytes of a size_t)");
    if (file_type == 1) {
      if (data_size != 4 && data_size != 8)
        fail(size_at,
             "data size must be 4 or 8 (bytes of a size_t), got " + std::to_string(data_size));
      size_bytes_ = static_cast<std::size_t>(data_size);
      binary_ = true;
      mesh_.binary = true;
      begin_data();
      const std::size_t one_at = pos_;
      const std::uint64_t one = raw_unsigned(4, "the int 1 that gives the byte order");
      if (one == 0x01000000u) {
        swap_ = true;
      } else if (one != 1) {
        fail(one_at, "expected the int 1 that gives the byte order, got " + std::to_string(one));
      }
    }
    expect_end("MeshFormat");
  }

  void read_physical_names() {
    // Text in binary files too.
    const bool was_binary = binary_;
    binary_ = false;
    const std::size_t at = mark();
    const std::uint64_t count = ascii_integer<std::uint64_t>("the number of physical names");
    check_count(count, 6, at, "the number of physical names");
    for (std::uint64_t i = 0; i < count; ++i) {
      GmshPhysicalName p;
      const std::size_t dim_at = mark();
      p.dim = read_int("a physical group's dimension");
      if (p.dim < 0 || p.dim > 3)
        fail(dim_at, "a physical group's dimension must be 0 to 3, got " + std::to_string(p.dim));
      p.tag = read_int("a physical group's tag");
      skip_space();
      if (pos_ >= s_.size() || s_[pos_] != '"')
        fail(pos_, "expected a physical group's name in double quotes");
      const std::size_t close = s_.find('"', pos_ + 1);
      const std::size_t line_end = s_.find('\n', pos_ + 1);
      if (close == std::string_view::npos ||
          (line_end != std::string_view::npos && close > line_end))
        fail(pos_, "a physical group's name has no closing double quote on its line");
      p.name = std::string(s_.substr(pos_ + 1, close - pos_ - 1));
      pos_ = close + 1;
      mesh_.physical_names.push_back(std::move(p));
    }
    binary_ = was_binary;
  }

  void read_entities() {
    std::array<std::uint64_t, 4> counts{};
    const char* names[4] = {"points", "curves", "surfaces", "volumes"};
    for (int d = 0; d < 4; ++d) {
      const std::size_t at = mark();
      counts[d] = read_size(std::string("the number of ") + names[d] + " in $Entities");
      check_count(counts[d], binary_ ? 4 + 24 + size_bytes_ : 10, at,
                  std::string("the number of ") + names[d]);
    }
    for (int d = 0; d < 4; ++d) {
      for (std::uint64_t i = 0; i < counts[d]; ++i) {
        const std::string what =
            std::string("entity ") + std::to_string(i + 1) + " of the " + names[d] + ": ";
        const int tag = read_int(what + "its tag");
        // A point has its coordinates, the others their bounding box.
        for (int k = 0; k < (d == 0 ? 3 : 6); ++k)
          read_double(what + (d == 0 ? "a coordinate" : "a bounding box coordinate"));
        const std::size_t at = mark();
        const std::uint64_t physical_count = read_size(what + "the number of physical tags");
        check_count(physical_count, binary_ ? 4 : 2, at, what + "the number of physical tags");
        std::vector<int>& tags = mesh_.entity_physical_tags[{d, tag}];
        for (std::uint64_t p = 0; p < physical_count; ++p)
          tags.push_back(read_int(what + "a physical tag"));
        if (d > 0) {
          const std::size_t bound_at = mark();
          const std::uint64_t bounding = read_size(what + "the number of bounding entities");
          check_count(bounding, binary_ ? 4 : 2, bound_at,
                      what + "the number of bounding entities");
          for (std::uint64_t b = 0; b < bounding; ++b)
            read_int(what + "a bounding entity's tag");
        }
      }
    }
  }

  void read_nodes() {
    const std::size_t at = mark();
    const std::uint64_t blocks = read_size("the number of node blocks");
    const std::uint64_t total = read_size("the number of nodes");
    read_size("the smallest node tag");
    read_size("the largest node tag");
    const std::size_t node_bytes = binary_ ? size_bytes_ + 24 : 8;
    check_count(blocks, binary_ ? 12 + size_bytes_ : 8, at, "the number of node blocks");
    check_count(total, node_bytes, at, "the number of nodes");
    mesh_.nodes.reserve(total);
    for (std::uint64_t b = 0; b < blocks; ++b) {
      const std::string what = "node block " + std::to_string(b + 1) + ": ";
      const std::size_t dim_at = mark();
      const int dim = read_int(what + "the entity dimension");
      if (dim < 0 || dim > 3)
        fail(dim_at, what + "the entity dimension must be 0 to 3, got " + std::to_string(dim));
      const int entity = read_int(what + "the entity tag");
      const std::size_t parametric_at = mark();
      const int parametric = read_int(what + "the parametric flag");
      if (parametric != 0 && parametric != 1)
        fail(parametric_at,
             what + "the parametric flag must be 0 or 1, got " + std::to_string(parametric));
      const std::size_t count_at = mark();
      const std::uint64_t count = read_size(what + "the number of nodes");
      check_count(count, node_bytes, count_at, what + "the number of nodes");
      if (count > total - mesh_.nodes.size())
        fail(count_at, what + "holds more nodes than the " + std::to_string(total) +
                           " the section's header gives");
      const std::size_t first = mesh_.nodes.size();
      for (std::uint64_t i = 0; i < count; ++i) {
        GmshNode node;
        node.tag = read_size(what + "a node tag");
        node.entity_dim = dim;
        node.entity_tag = entity;
        mesh_.nodes.push_back(node);
      }
      // x y z, then the parametric coordinates (as many as the entity's dimension).
      const int extra = parametric ? dim : 0;
      for (std::uint64_t i = 0; i < count; ++i) {
        GmshNode& node = mesh_.nodes[first + i];
        const std::string of = what + "node " + std::to_string(node.tag) + ": ";
        for (int k = 0; k < 3; ++k)
          node.position[k] = read_double(of + "coordinate " + "xyz"[k]);
        for (int k = 0; k < extra; ++k)
          read_double(of + "a parametric coordinate");
      }
    }
    if (mesh_.nodes.size() != total)
      fail(pos_, "the section's header gives " + std::to_string(total) + " nodes, its blocks " +
                     std::to_string(mesh_.nodes.size()));
  }

  void read_elements() {
    const std::size_t at = mark();
    const std::uint64_t blocks = read_size("the number of element blocks");
    const std::uint64_t total = read_size("the number of elements");
    read_size("the smallest element tag");
    read_size("the largest element tag");
    const std::size_t element_bytes = binary_ ? 2 * size_bytes_ : 4;
    check_count(blocks, binary_ ? 12 + size_bytes_ : 8, at, "the number of element blocks");
    check_count(total, element_bytes, at, "the number of elements");
    mesh_.elements.reserve(total);
    for (std::uint64_t b = 0; b < blocks; ++b) {
      const std::string what = "element block " + std::to_string(b + 1) + ": ";
      const std::size_t dim_at = mark();
      const int dim = read_int(what + "the entity dimension");
      if (dim < 0 || dim > 3)
        fail(dim_at, what + "the entity dimension must be 0 to 3, got " + std::to_string(dim));
      const int entity = read_int(what + "the entity tag");
      const std::size_t type_at = mark();
      const int type = read_int(what + "the element type");
      const TypeInfo* info = find_type(type);
      if (!info)
        fail(type_at, what + "element type " + std::to_string(type) +
                          " is not one this reader knows (types 1 to 19: points, lines, "
                          "triangles, quadrangles, tetrahedra, hexahedra, prisms, pyramids)");
      if (info->dim != dim)
        fail(type_at, what + "a block of a dimension-" + std::to_string(dim) + " entity holds " +
                          info->name + "s (type " + std::to_string(type) + ", dimension " +
                          std::to_string(info->dim) + ")");
      const std::size_t count_at = mark();
      const std::uint64_t count = read_size(what + "the number of elements");
      check_count(count, binary_ ? size_bytes_ * (1 + info->nodes) : 2 * (1 + info->nodes),
                  count_at, what + "the number of elements");
      if (count > total - mesh_.elements.size())
        fail(count_at, what + "holds more elements than the " + std::to_string(total) +
                           " the section's header gives");
      for (std::uint64_t i = 0; i < count; ++i) {
        GmshElement e;
        e.type = type;
        e.entity_dim = dim;
        e.entity_tag = entity;
        e.tag = read_size(what + "an element tag");
        e.nodes.resize(static_cast<std::size_t>(info->nodes));
        for (std::uint64_t& n : e.nodes)
          n = read_size(what + "element " + std::to_string(e.tag) + ": a node tag (" +
                        std::to_string(info->nodes) + " for a " + info->name + ")");
        mesh_.elements.push_back(std::move(e));
      }
    }
    if (mesh_.elements.size() != total)
      fail(pos_, "the section's header gives " + std::to_string(total) + " elements, its " +
                     "blocks " + std::to_string(mesh_.elements.size()));
  }
};

}  // namespace

int gmsh_element_node_count(int type) {
  const TypeInfo* t = find_type(type);
  return t ? t->nodes : 0;
}

std::string gmsh_element_type_name(int type) {
  const TypeInfo* t = find_type(type);
  return t ? t->name : "unknown element type";
}

int gmsh_element_dimension(int type) {
  const TypeInfo* t = find_type(type);
  return t ? t->dim : -1;
}

GmshMesh parse_gmsh(std::string_view bytes, const std::string& file) {
  GmshMesh mesh = Parser(bytes, file).parse();
  return mesh;
}

GmshMesh read_gmsh_file(const std::string& path, std::uint64_t max_bytes) {
  // Only a regular file: a FIFO or a device (/dev/stdin) would block or never end.
  std::string bytes;
  try {
    bytes = read_input_file(path, max_bytes);
  } catch (const InputFileError& e) {
    if (e.problem == InputFileError::Problem::too_large)
      throw MeshFormatError("'" + path + "': the mesh file has " + std::to_string(e.size) +
                            " bytes, more than the " + std::to_string(max_bytes) + " allowed");
    throw MeshFormatError("'" + path + "': cannot open the mesh file: " + e.reason());
  }
  GmshMesh mesh = parse_gmsh(bytes, "'" + path + "'");
  mesh.file = path;
  return mesh;
}

}  // namespace rheosim
