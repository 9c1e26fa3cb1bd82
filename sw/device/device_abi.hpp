#pragma once

// The accelerator's programming interface as the host sees it: register map, commands,
// status and error codes, and the byte layout of the tables it reads from and writes to
// DRAM. The driver is written against this header only; the hardware model implements it.
// All multi-byte values are little-endian; "real" is a float64 or float32 word, as the
// FORMAT register says (a fixed-point device takes and gives float64 words: its DMA converts).

#include <cstddef>
#include <cstdint>
#include <cstring>
#include <vector>

namespace rheosim::device {

inline constexpr std::uint32_t kDeviceId = 0x52484531;  // "RHE1"

// Register offsets from the accelerator's base address. 32-bit registers unless noted.
namespace reg {
inline constexpr std::uint64_t kId = 0x000;                  // RO  kDeviceId
inline constexpr std::uint64_t kFormat = 0x004;              // RO  bytes per real: 8 or 4
inline constexpr std::uint64_t kElementUnits = 0x008;        // RO  P
inline constexpr std::uint64_t kInitiationInterval = 0x00C;  // RO  II [cycles]
inline constexpr std::uint64_t kAdderLatency = 0x010;        // RO  A [cycles]
inline constexpr std::uint64_t kBanks = 0x014;               // RO  accumulator banks
inline constexpr std::uint64_t kPointCapacity = 0x018;       // RO  local memory size [points]
inline constexpr std::uint64_t kElementCapacity = 0x01C;     // RO  local memory size [elements]
inline constexpr std::uint64_t kControl = 0x020;             // RW  command | kStart
inline constexpr std::uint64_t kStatus = 0x024;              // RO  status bits
inline constexpr std::uint64_t kErrorCode = 0x028;           // RO  error code
inline constexpr std::uint64_t kErrorIndex = 0x02C;          // RO  element or point at fault
inline constexpr std::uint64_t kIrqEnable = 0x030;           // RW  irq bits
inline constexpr std::uint64_t kIrqStatus = 0x034;           // W1C irq bits
inline constexpr std::uint64_t kSteps = 0x038;               // RW  steps of the next RUN
inline constexpr std::uint64_t kFlags = 0x03C;               // RW  flag bits
inline constexpr std::uint64_t kPointCount = 0x040;          // RW  N
inline constexpr std::uint64_t kElementCount = 0x044;        // RW  K
inline constexpr std::uint64_t kProbeCount = 0x048;          // RW  probe points
inline constexpr std::uint64_t kMaterialCount = 0x04C;       // RW  materials
inline constexpr std::uint64_t kStepCounter = 0x050;         // RO  64-bit: steps done since LOAD
inline constexpr std::uint64_t kErrorAddress = 0x058;        // RO  64-bit: failing bus address
inline constexpr std::uint64_t kDt = 0x060;                  // RW  64-bit: dt [s], double bits
inline constexpr std::uint64_t kMinLength = 0x068;           // RW  64-bit: collapse length [m]
inline constexpr std::uint64_t kDriveDirection = 0x070;      // RW  3 x 64-bit: unit vector
inline constexpr std::uint64_t kMaterialCapacity = 0x090;    // RO  local memory size [materials]
inline constexpr std::uint64_t kErrorDetail = 0x094;         // RO  fixed_overflow: see below
// DRAM addresses of the tables, 64-bit each.
inline constexpr std::uint64_t kElementTable = 0x100;     // in:  K element records
inline constexpr std::uint64_t kPointTable = 0x108;       // in:  N point records
inline constexpr std::uint64_t kStateTable = 0x110;       // in/out: N state records
inline constexpr std::uint64_t kDamperTable = 0x118;      // in/out: K reals, damper lengths D [m]
inline constexpr std::uint64_t kExternalTable = 0x120;    // in:  N x 3 reals [N]
inline constexpr std::uint64_t kForceTable = 0x128;       // out: N x 3 reals, internal forces [N]
inline constexpr std::uint64_t kDamperRateTable = 0x130;  // out: K reals, dD/dt [m/s]
inline constexpr std::uint64_t kDriveTable = 0x138;       // in:  steps x drive records
inline constexpr std::uint64_t kProbeList = 0x140;        // in:  probe point ids (u32)
inline constexpr std::uint64_t kProbeTable = 0x148;       // out: probe records
inline constexpr std::uint64_t kMaterialTable = 0x150;    // in:  material records
inline constexpr std::uint64_t kEnd = 0x158;
}  // namespace reg

// CONTROL: write a command with kStart set to start it. Writing while BUSY is refused.
enum class Command : std::uint32_t {
  load = 1,      // DMA all input tables into local memory; resets the step counter
  run = 2,       // run STEPS steps: forces, accumulation, node update; probe table out
  evaluate = 3,  // one force pass on the state table: force and damper-rate tables out
  store = 4,     // state and damper tables out
};
inline constexpr std::uint32_t kStart = 1u << 8;
inline constexpr std::uint32_t kCommandMask = 0xFF;

// STATUS bits.
inline constexpr std::uint32_t kBusy = 1u << 0;
inline constexpr std::uint32_t kDone = 1u << 1;
inline constexpr std::uint32_t kError = 1u << 2;

// IRQ_ENABLE / IRQ_STATUS bits.
inline constexpr std::uint32_t kIrqDone = 1u << 0;
inline constexpr std::uint32_t kIrqError = 1u << 1;

// FLAGS bits.
inline constexpr std::uint32_t kDriveEnable = 1u << 0;    // driven points follow the drive table
inline constexpr std::uint32_t kExternalDirty = 1u << 1;  // RUN re-reads the external table first

enum class ErrorCode : std::uint32_t {
  none = 0,
  bus_error = 1,            // a DMA transfer failed; ERROR_ADDRESS holds the address
  element_collapsed = 2,    // ERROR_INDEX: the element (position in the element table)
  non_finite = 3,           // ERROR_INDEX: the point
  damper_out_of_range = 4,  // ERROR_INDEX: the element whose D left (0, l)
  bad_configuration = 5,    // counts zero or beyond the local memories
  bad_command = 6,
  fixed_overflow = 7,  // a fixed-point result beyond its format; ERROR_DETAIL says which
};

const char* to_string(ErrorCode code);

// The signal classes of a fixed-point device, each with its own format (docs/numerics.md).
enum class FixedSignal : std::uint32_t {
  position = 0,       // x [m], and the drive table's displacements
  velocity = 1,       // v [m/s], and the drive table's speeds
  damper_length = 2,  // D [m], and the natural lengths L
  force = 3,          // an element circuit's output f e [N]
  accumulator = 4,    // the fabric's per-point sums and the external forces [N]
  material = 5,       // k1, c1, c2, 1/(c1 + c2), dt, dt/m, the drive direction
  intermediate = 6,   // the element circuit's internal values (differences, products, l, 1/l)
};
inline constexpr int kFixedSignalCount = 7;
const char* to_string(FixedSignal signal);

// What ERROR_INDEX counts when ERROR_CODE is fixed_overflow.
enum class ErrorSubject : std::uint32_t { point = 0, element = 1, material = 2 };
const char* to_string(ErrorSubject subject);

// ERROR_DETAIL of a fixed_overflow: bits 0-7 the FixedSignal, bits 8-15 the ErrorSubject.
constexpr std::uint32_t error_detail(FixedSignal signal, ErrorSubject subject) {
  return static_cast<std::uint32_t>(signal) | static_cast<std::uint32_t>(subject) << 8;
}

// Point kinds in the point table.
enum class PointMode : std::uint32_t { free = 0, fixed = 1, driven = 2 };

// Little-endian packing of table fields.
inline void put_u32(std::vector<std::uint8_t>& out, std::uint32_t v) {
  for (int b = 0; b < 4; ++b)
    out.push_back(static_cast<std::uint8_t>(v >> (8 * b)));
}
inline std::uint32_t get_u32(const std::uint8_t* p) {
  return std::uint32_t(p[0]) | std::uint32_t(p[1]) << 8 | std::uint32_t(p[2]) << 16 |
         std::uint32_t(p[3]) << 24;
}
inline void put_u64(std::vector<std::uint8_t>& out, std::uint64_t v) {
  for (int b = 0; b < 8; ++b)
    out.push_back(static_cast<std::uint8_t>(v >> (8 * b)));
}
inline std::uint64_t get_u64(const std::uint8_t* p) {
  return std::uint64_t(get_u32(p)) | std::uint64_t(get_u32(p + 4)) << 32;
}
inline std::uint64_t double_bits(double v) {
  std::uint64_t bits;
  std::memcpy(&bits, &v, sizeof bits);
  return bits;
}
inline double bits_double(std::uint64_t bits) {
  double v;
  std::memcpy(&v, &bits, sizeof v);
  return v;
}
// A real in the device's format; float32 rounds to nearest.
inline void put_real(std::vector<std::uint8_t>& out, double v, unsigned real_bytes) {
  if (real_bytes == 8) {
    put_u64(out, double_bits(v));
  } else {
    const float f = static_cast<float>(v);
    std::uint32_t bits;
    std::memcpy(&bits, &f, sizeof bits);
    put_u32(out, bits);
  }
}
inline double get_real(const std::uint8_t* p, unsigned real_bytes) {
  if (real_bytes == 8) return bits_double(get_u64(p));
  const std::uint32_t bits = get_u32(p);
  float f;
  std::memcpy(&f, &bits, sizeof f);
  return f;
}

// The table records. Each lists its fields once, in bus order, in `fields`; the codec below
// derives a record's size, its encoder and its decoder from that list, so the driver and the
// hardware model cannot disagree on a layout. "real" fields take the device's real size.
//   element:  u32 start, u32 end, u32 material, u32 reserved, real natural_length
//   material: real k1, c1, c2, 1/(c1 + c2)
//   point:    real mass, real x0[3], u32 mode, u32 reserved
//   state:    real x[3], real v[3]
//   drive:    real displacement at the step's end [m], real speed [m/s]
//   probe:    real x[3] (start of the run's first step), real internal force[3] (that step)
// The damper, damper-rate, external-force and force tables are plain arrays of reals.
struct ElementTableRecord {
  std::uint32_t start = 0, end = 0, material = 0;
  double natural_length_m = 0;
  template <class Fields, class Self>
  static constexpr void fields(Fields& f, Self& r) {
    f.u32(r.start);
    f.u32(r.end);
    f.u32(r.material);
    f.reserved_u32();
    f.real(r.natural_length_m);
  }
};

struct MaterialTableRecord {
  double k1 = 0, c1 = 0, c2 = 0, inv_c1_plus_c2 = 0;  // [N/m], [N s/m], [N s/m], [m/(N s)]
  template <class Fields, class Self>
  static constexpr void fields(Fields& f, Self& r) {
    f.real(r.k1);
    f.real(r.c1);
    f.real(r.c2);
    f.real(r.inv_c1_plus_c2);
  }
};

struct PointTableRecord {
  double mass_kg = 0;
  double x0[3] = {0, 0, 0};  // [m]
  PointMode mode = PointMode::free;
  template <class Fields, class Self>
  static constexpr void fields(Fields& f, Self& r) {
    f.real(r.mass_kg);
    for (auto& x : r.x0)
      f.real(x);
    f.mode(r.mode);
    f.reserved_u32();
  }
};

struct StateRecord {
  double x[3] = {0, 0, 0};  // [m]
  double v[3] = {0, 0, 0};  // [m/s]
  template <class Fields, class Self>
  static constexpr void fields(Fields& f, Self& r) {
    for (auto& x : r.x)
      f.real(x);
    for (auto& v : r.v)
      f.real(v);
  }
};

struct DriveRecord {
  double displacement_m = 0, speed_m_s = 0;
  template <class Fields, class Self>
  static constexpr void fields(Fields& f, Self& r) {
    f.real(r.displacement_m);
    f.real(r.speed_m_s);
  }
};

struct ProbeRecord {
  double x[3] = {0, 0, 0};      // [m]
  double force[3] = {0, 0, 0};  // [N]
  template <class Fields, class Self>
  static constexpr void fields(Fields& f, Self& r) {
    for (auto& x : r.x)
      f.real(x);
    for (auto& force : r.force)
      f.real(force);
  }
};

namespace codec {

struct Sizer {
  unsigned real_bytes;
  std::size_t bytes = 0;
  constexpr void u32(const std::uint32_t&) { bytes += 4; }
  constexpr void reserved_u32() { bytes += 4; }
  constexpr void mode(const PointMode&) { bytes += 4; }
  constexpr void real(const double&) { bytes += real_bytes; }
};

struct Writer {
  unsigned real_bytes;
  std::vector<std::uint8_t>& out;
  void u32(std::uint32_t v) { put_u32(out, v); }
  void reserved_u32() { put_u32(out, 0); }
  void mode(PointMode m) { put_u32(out, static_cast<std::uint32_t>(m)); }
  void real(double v) { put_real(out, v, real_bytes); }
};

struct Reader {
  unsigned real_bytes;
  const std::uint8_t* at;
  void u32(std::uint32_t& v) { v = get_u32(at), at += 4; }
  void reserved_u32() { at += 4; }
  // Any word: the device checks a mode against the enumerators where it uses one.
  void mode(PointMode& m) { m = static_cast<PointMode>(get_u32(at)), at += 4; }
  void real(double& v) { v = get_real(at, real_bytes), at += real_bytes; }
};

}  // namespace codec

// Bytes of one record for a real of `real_bytes` (8 or 4).
template <class Record>
constexpr std::size_t record_bytes(unsigned real_bytes) {
  codec::Sizer sizer{real_bytes};
  const Record record{};
  Record::fields(sizer, record);
  return sizer.bytes;
}

// Appends a record's bytes to `out`.
template <class Record>
void encode(const Record& record, unsigned real_bytes, std::vector<std::uint8_t>& out) {
  codec::Writer writer{real_bytes, out};
  Record::fields(writer, record);
}

// Record `index` of a table of such records.
template <class Record>
Record decode(const std::uint8_t* table, std::size_t index, unsigned real_bytes) {
  Record record;
  codec::Reader reader{real_bytes, table + index * record_bytes<Record>(real_bytes)};
  Record::fields(reader, record);
  return record;
}

constexpr std::size_t element_record_bytes(unsigned real_bytes) {
  return record_bytes<ElementTableRecord>(real_bytes);
}
constexpr std::size_t material_record_bytes(unsigned real_bytes) {
  return record_bytes<MaterialTableRecord>(real_bytes);
}
constexpr std::size_t point_record_bytes(unsigned real_bytes) {
  return record_bytes<PointTableRecord>(real_bytes);
}
constexpr std::size_t state_record_bytes(unsigned real_bytes) {
  return record_bytes<StateRecord>(real_bytes);
}
constexpr std::size_t drive_record_bytes(unsigned real_bytes) {
  return record_bytes<DriveRecord>(real_bytes);
}
constexpr std::size_t probe_record_bytes(unsigned real_bytes) {
  return record_bytes<ProbeRecord>(real_bytes);
}

}  // namespace rheosim::device
