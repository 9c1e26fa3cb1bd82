#include "hw/rtl/verilog_emitter.hpp"

#include <algorithm>
#include <set>
#include <sstream>
#include <stdexcept>

#include "hw/resources/resource_model.hpp"

namespace rheosim::hw {

namespace {

using K = GraphOpKind;

std::string num(long long v) {
  return std::to_string(v);
}

// `name`, a signed word of `w` bits, sign-extended to `to` bits.
std::string sext(const std::string& name, int w, int to) {
  if (to == w) return name;
  if (to < w) throw std::logic_error("sext: narrowing");
  return "{{" + num(to - w) + "{" + name + "[" + num(w - 1) + "]}}, " + name + "}";
}

// The signed constant 2^k in `w` bits.
std::string pow2(int k, int w) {
  return "(" + num(w) + "'sd1 <<< " + num(k) + ")";
}

struct Emitter {
  const CircuitSchedule& s;
  const OperatorGraph& g;
  const FixedPointConfig& fixed;
  bool nearest;
  std::uint32_t depth;
  std::ostringstream decl, comb, seq;
  std::vector<int> width, ready, last_use;
  // Which operations can saturate at all (the square root and reciprocal keep their logic
  // whatever the bounds: it also answers a negative radicand or a zero divisor).
  GraphValueBounds bounds;

  Emitter(const CircuitSchedule& schedule, const FixedPointConfig& f)
      : s(schedule),
        g(*schedule.graph),
        fixed(f),
        nearest(f.mode.rounding == Rounding::nearest),
        depth(schedule.depth),
        bounds(graph_value_bounds(*schedule.graph, f)) {}

  bool is_bit(int v) const {
    if (g.is_input(v)) return g.inputs[static_cast<std::size_t>(v)].control;
    return g.op_of(v).kind == K::less || g.op_of(v).kind == K::positive;
  }
  FixedFormat format(int v) const { return value_format(g, v, fixed); }
  std::string base(int v) const { return verilog_port_name(g, v); }
  std::string at(int v, std::uint32_t t) const { return "v_" + base(v) + "_s" + num(t); }
  std::string ovf_at(int v, std::uint32_t t) const { return "o_" + base(v) + "_s" + num(t); }

  void plan() {
    const int n = g.value_count();
    width.assign(static_cast<std::size_t>(n), 1);
    ready.assign(static_cast<std::size_t>(n), 0);
    last_use.assign(static_cast<std::size_t>(n), 0);
    for (int v = 0; v < n; ++v) {
      width[static_cast<std::size_t>(v)] = is_bit(v) ? 1 : format(v).width();
      if (!g.is_input(v))
        ready[static_cast<std::size_t>(v)] =
            static_cast<int>(s.ready[static_cast<std::size_t>(v - g.input_count())]);
    }
    for (std::size_t i = 0; i < g.ops.size(); ++i) {
      for (int k = 0; k < operand_count(g.ops[i].kind); ++k) {
        int& u = last_use[static_cast<std::size_t>(g.ops[i].operands[k])];
        u = std::max(u, static_cast<int>(s.start[i]));
      }
      const int v = g.input_count() + static_cast<int>(i);
      if (g.ops[i].output) last_use[static_cast<std::size_t>(v)] = static_cast<int>(depth);
    }
  }

  // A value's registers from the cycle after it is ready to its last use (and its
  // saturation bit's to `depth`).
  void carry(int v) {
    const int w = width[static_cast<std::size_t>(v)];
    const int r = ready[static_cast<std::size_t>(v)];
    const std::string range = w > 1 ? "[" + num(w - 1) + ":0] " : "";
    for (int t = r + 1; t <= last_use[static_cast<std::size_t>(v)]; ++t) {
      decl << "  reg " << (w > 1 ? "signed " : "") << range << at(v, static_cast<std::uint32_t>(t))
           << ";\n";
      seq << "    " << at(v, static_cast<std::uint32_t>(t))
          << " <= " << at(v, static_cast<std::uint32_t>(t - 1)) << ";\n";
    }
  }
  void carry_ovf(int v) {
    for (int t = ready[static_cast<std::size_t>(v)] + 1; t <= static_cast<int>(depth); ++t) {
      decl << "  reg " << ovf_at(v, static_cast<std::uint32_t>(t)) << ";\n";
      seq << "    " << ovf_at(v, static_cast<std::uint32_t>(t))
          << " <= " << ovf_at(v, static_cast<std::uint32_t>(t - 1)) << ";\n";
    }
  }

  // Rounds the exact value `x` (ew bits, `from` fraction bits) into `to` and saturates it:
  // statements into the always block, result in `r`, flag in `o`. An operation that the
  // formats alone keep in range (`saturates` false: graph_value_bounds) gets no saturation
  // logic, and its flag is a constant 0.
  void round_and_fit(std::ostringstream& b, const std::string& x, const std::string& r,
                     const std::string& o, int ew, int from, const FixedFormat& to,
                     bool saturates = true) {
    const int shift = from - to.fraction_bits;
    if (shift > 0) {
      if (nearest)
        b << "    " << r << " = (" << x << " + " << pow2(shift - 1, ew) << ") >>> " << shift
          << ";\n";
      else
        b << "    " << r << " = " << x << " >>> " << shift << ";\n";
    } else if (shift < 0) {
      b << "    " << r << " = " << x << " <<< " << -shift << ";\n";
    } else {
      b << "    " << r << " = " << x << ";\n";
    }
    b << "    " << o << " = 1'b0;\n";
    if (!saturates) return;
    const std::string max = "(" + pow2(to.width() - 1, ew) + " - " + num(ew) + "'sd1)";
    const std::string min = "(-" + pow2(to.width() - 1, ew) + ")";
    b << "    if (" << r << " > " << max << ") begin " << r << " = " << max << "; " << o
      << " = 1'b1; end\n";
    b << "    if (" << r << " < " << min << ") begin " << r << " = " << min << "; " << o
      << " = 1'b1; end\n";
  }

  // p = a * b (pw bits) as the DSP48E2 tiles dsp_tiles counts: one `*` where one block's
  // 27 x 18 signed multiplier takes it; otherwise the operand on the 27-bit port in chunks of 26
  // bits and the other in chunks of 17, each chunk below the top one zero-extended (the block
  // is signed only), every pair of chunks one block's product, their sum shifted into place.
  // Written out because synthesis would split a wide `*` its own way (Yosys 0.23 in 17-bit
  // slices, without turning the slices), into more blocks than the tiling needs.
  void product(const std::string& p, int pw, const std::string& a, int wa, const std::string& b,
               int wb) {
    // The blocks the schedule timed and the resource model counts (the built-in cost table's).
    static const DspShape dsp = CostTable::builtin().fixed_point.dsp_shape;
    if (dsp_tiles(wa, wb, dsp) == 1) {
      decl << "  wire signed [" << pw - 1 << ":0] " << p << " = " << a << " * " << b << ";\n";
      return;
    }
    std::string x = a, y = b;
    int wx = wa, wy = wb;
    if (dsp_chunks(wb, dsp.a_bits) * dsp_chunks(wa, dsp.b_bits) <
        dsp_chunks(wa, dsp.a_bits) * dsp_chunks(wb, dsp.b_bits)) {
      std::swap(x, y);
      std::swap(wx, wy);
    }
    // The chunks of a signed `w`-bit word for a `port`-bit signed input: names, widths, shifts.
    struct Chunk {
      std::string name;
      int width, shift;
    };
    auto split = [&](const std::string& word, int w, int port, const std::string& tag) {
      std::vector<Chunk> chunks;
      const int n = static_cast<int>(dsp_chunks(w, port));
      for (int k = 0; k < n; ++k) {
        const int low = k * (port - 1);
        const std::string name = p + "_" + tag + num(k);
        if (k + 1 < n) {
          decl << "  wire signed [" << port - 1 << ":0] " << name << " = {1'b0, " << word << "["
               << low + port - 2 << ":" << low << "]};\n";
          chunks.push_back({name, port, low});
        } else {
          decl << "  wire signed [" << w - low - 1 << ":0] " << name << " = " << word << "["
               << w - 1 << ":" << low << "];\n";
          chunks.push_back({name, w - low, low});
        }
      }
      return chunks;
    };
    const std::vector<Chunk> xs = split(x, wx, dsp.a_bits, "a");
    const std::vector<Chunk> ys = split(y, wy, dsp.b_bits, "b");
    std::string sum;
    for (const Chunk& cx : xs)
      for (const Chunk& cy : ys) {
        const std::string pp = cx.name + cy.name.substr(p.size());
        const int w = cx.width + cy.width;
        decl << "  wire signed [" << w - 1 << ":0] " << pp << " = " << cx.name << " * " << cy.name
             << ";\n";
        if (!sum.empty()) sum += " + ";
        const int shift = cx.shift + cy.shift;
        sum += shift == 0 ? sext(pp, w, pw) : "(" + sext(pp, w, pw) + " << " + num(shift) + ")";
      }
    decl << "  wire signed [" << pw - 1 << ":0] " << p << " = " << sum << ";\n";
  }

  void op(std::size_t i) {
    const GraphOp& op = g.ops[i];
    const int v = g.input_count() + static_cast<int>(i);
    const std::string name = base(v);
    const std::uint32_t st = s.start[i];
    auto opnd = [&](int k) { return at(op.operands[k], st); };
    auto w_of = [&](int k) { return width[static_cast<std::size_t>(op.operands[k])]; };
    auto f_of = [&](int k) { return format(op.operands[k]); };
    const std::string c = "c_" + name, co = "c_" + name + "_ovf";
    std::ostringstream b;
    if (op.kind == K::less || op.kind == K::positive) {
      decl << "  wire " << c << ";\n";
      if (op.kind == K::less)
        comb << "  assign " << c << " = " << opnd(0) << " < " << opnd(1) << ";\n";
      else
        comb << "  assign " << c << " = " << opnd(0) << " > " << w_of(0) << "'sd0;\n";
      emit_result(v, c, "");
      return;
    }
    const FixedFormat to = format(v);
    const int w = to.width();
    decl << "  wire signed [" << w - 1 << ":0] " << c << ";\n  wire " << co << ";\n";
    int ew = 0, from = 0;
    std::string x;
    switch (op.kind) {
      case K::add:
      case K::sub:
      case K::accumulate: {
        const FixedFormat fa = f_of(0), fb = f_of(1);
        from = std::max(fa.fraction_bits, fb.fraction_bits);
        const int wa = w_of(0) + from - fa.fraction_bits, wb = w_of(1) + from - fb.fraction_bits;
        ew = std::max(wa, wb) + 1;
        ew = std::max(
            {ew + std::max(0, to.fraction_bits - from) + 1, from - to.fraction_bits + 2, w + 2});
        const std::string a =
            "(" + sext(opnd(0), w_of(0), ew) + " <<< " + num(from - fa.fraction_bits) + ")";
        const std::string bb =
            "(" + sext(opnd(1), w_of(1), ew) + " <<< " + num(from - fb.fraction_bits) + ")";
        if (op.kind == K::add)
          x = a + " + " + bb;
        else if (op.kind == K::sub)
          x = a + " - " + bb;
        else
          x = "(" + at(g.find("first"), st) + " ? " + num(ew) + "'sd0 : " + a + ") + (" +
              at(g.find("subtract"), st) + " ? -" + bb + " : " + bb + ")";
        break;
      }
      case K::add3: {
        from = f_of(0).fraction_bits;
        ew = std::max({w_of(0) + 2 + std::max(0, to.fraction_bits - from) + 1,
                       from - to.fraction_bits + 2, w + 2});
        x = sext(opnd(0), w_of(0), ew) + " + " + sext(opnd(1), w_of(1), ew) + " + " +
            sext(opnd(2), w_of(2), ew);
        break;
      }
      case K::mul:
      case K::mul_negated: {
        from = f_of(0).fraction_bits + f_of(1).fraction_bits;
        const int pw = w_of(0) + w_of(1);
        ew = std::max({pw + 1 + std::max(0, to.fraction_bits - from) + 1,
                       from - to.fraction_bits + 2, w + 2});
        const std::string p = "p_" + name;
        product(p, pw, opnd(0), w_of(0), opnd(1), w_of(1));
        x = (op.kind == K::mul_negated ? "-" : "") + sext(p, pw, ew);
        break;
      }
      case K::sqrt:
        sqrt_op(b, op, v, name, opnd(0), w_of(0), f_of(0), to, c, co);
        return;
      case K::reciprocal:
        reciprocal_op(b, op, v, name, opnd(0), w_of(0), f_of(0), to, c, co);
        return;
      default:
        throw std::logic_error("emit: unexpected operation");
    }
    const std::string xr = "x_" + name, rr = "r_" + name, orr = "f_" + name;
    const bool saturates = !bounds.saturation_free[static_cast<std::size_t>(v)];
    if (saturates) {
      decl << "  reg signed [" << ew - 1 << ":0] " << xr << ", " << rr << ";\n  reg " << orr
           << ";\n";
    } else {
      // The rounded value's bits above the format are copies of its sign, never read.
      decl << "  reg signed [" << ew - 1 << ":0] " << xr
           << ";\n  /* verilator lint_off UNUSEDSIGNAL */ reg signed [" << ew - 1 << ":0] " << rr
           << "; /* verilator lint_on UNUSEDSIGNAL */\n  reg " << orr << ";\n";
    }
    b << "  always @* begin\n    " << xr << " = " << x << ";\n";
    round_and_fit(b, xr, rr, orr, ew, from, to, saturates);
    b << "  end\n";
    comb << b.str();
    comb << "  assign " << c << " = " << rr << "[" << w - 1 << ":0];\n  assign " << co << " = "
         << orr << ";\n";
    emit_result(v, c, co);
  }

  // sqrt(a) into `to`: fixed_sqrt's scaling (the root of a 2^k, j extra bits), a
  // digit-by-digit recurrence over the radicand's bit pairs, then rounding by the remainder.
  void sqrt_op(std::ostringstream& b, const GraphOp&, int v, const std::string& name,
               const std::string& a, int wa, const FixedFormat& fa, const FixedFormat& to,
               const std::string& c, const std::string& co) {
    const int k = 2 * to.fraction_bits - fa.fraction_bits;
    const int j = k >= 0 ? 0 : (1 - k) / 2;
    const int sh = k + 2 * j;
    int mw = wa - 1 + sh;
    mw += mw % 2;
    mw = std::max(mw, 4);
    const int rb = mw / 2;  // iterations: result bits of the root
    const int w = to.width();
    const int ew = std::max(rb + 2, w + 2);
    const std::string m = "m_" + name, rem = "rem_" + name, root = "root_" + name,
                      trial = "trial_" + name, q = "q_" + name, r = "r_" + name, f = "f_" + name;
    decl << "  reg [" << mw - 1 << ":0] " << m << ";\n  reg [" << rb + 1 << ":0] " << rem << ", "
         << trial << ";\n  reg [" << rb - 1 << ":0] " << root << ";\n  reg signed [" << ew - 1
         << ":0] " << q << ", " << r << ";\n  reg " << f << ";\n  integer i_" << name << ";\n";
    b << "  always @* begin\n";
    // The radicand: a (not negative) scaled by 2^sh, in mw bits.
    b << "    " << m << " = " << mw << "'d0;\n";
    b << "    " << m << "[" << wa - 2 + sh << ":" << sh << "] = " << a << "[" << wa - 2 << ":0];\n";
    b << "    " << rem << " = " << rb + 2 << "'d0;\n    " << root << " = " << rb << "'d0;\n";
    b << "    for (i_" << name << " = " << rb - 1 << "; i_" << name << " >= 0; i_" << name
      << " = i_" << name << " - 1) begin\n";
    b << "      " << rem << " = {" << rem << "[" << rb - 1 << ":0], " << m << "[2 * i_" << name
      << " +: 2]};\n";
    b << "      " << trial << " = {" << root << ", 2'b01};\n";
    b << "      if (" << rem << " >= " << trial << ") begin\n        " << rem << " = " << rem
      << " - " << trial << ";\n        " << root << " = {" << root << "[" << rb - 2
      << ":0], 1'b1};\n      end else begin\n        " << root << " = {" << root << "[" << rb - 2
      << ":0], 1'b0};\n      end\n    end\n";
    const std::string root_ext = "$signed({" + num(ew - rb) + "'d0, " + root + "})";
    if (!nearest) {
      b << "    " << q << " = " << root_ext << " >>> " << j << ";\n";
    } else if (j == 0) {
      // sqrt(m) >= root + 1/2 exactly when m > root^2 + root: the remainder exceeds root.
      b << "    " << q << " = " << root_ext << " + ((" << rem << " > {2'b00, " << root << "}) ? "
        << ew << "'sd1 : " << ew << "'sd0);\n";
    } else {
      b << "    " << q << " = (" << root_ext << " + " << pow2(j - 1, ew) << ") >>> " << j << ";\n";
    }
    round_and_fit(b, q, r, f, ew, to.fraction_bits, to);
    b << "    if (" << a << "[" << wa - 1 << "]) begin " << r << " = " << ew << "'sd0; " << f
      << " = 1'b1; end\n";
    b << "  end\n";
    comb << b.str();
    comb << "  assign " << c << " = " << r << "[" << w - 1 << ":0];\n  assign " << co << " = " << f
         << ";\n";
    emit_result(v, c, co);
  }

  // 1 / b into `to`: 2^k / b, k = n_b + n_to, floored (truncate) or rounded to nearest (ties
  // up) as fixed_div, by a restoring division over the numerator's bits.
  void reciprocal_op(std::ostringstream& b, const GraphOp&, int v, const std::string& name,
                     const std::string& d_in, int wb, const FixedFormat& fb, const FixedFormat& to,
                     const std::string& c, const std::string& co) {
    const int k = fb.fraction_bits + to.fraction_bits;
    const int w = to.width();
    const int nw = std::max(k + 2, wb + 1) + 1;  // numerator bits
    const int dw = wb + 2;                       // divisor (2 |b|) and remainder bits
    const int ew = std::max(nw + 2, w + 2);
    const std::string neg = "neg_" + name, mag = "mag_" + name, num_r = "num_" + name,
                      den = "den_" + name, rem = "rem_" + name, quo = "quo_" + name,
                      q = "q_" + name, r = "r_" + name, f = "f_" + name;
    decl << "  reg " << neg << ";\n  reg [" << wb << ":0] " << mag << ";\n  reg [" << nw - 1
         << ":0] " << num_r << ", " << quo << ";\n  reg [" << dw - 1 << ":0] " << den << ", " << rem
         << ";\n  reg signed [" << ew - 1 << ":0] " << q << ", " << r << ";\n  reg " << f
         << ";\n  integer i_" << name << ";\n";
    b << "  always @* begin\n";
    b << "    " << neg << " = " << d_in << "[" << wb - 1 << "];\n";
    b << "    " << mag << " = " << neg << " ? -{" << d_in << "[" << wb - 1 << "], " << d_in
      << "} : {" << d_in << "[" << wb - 1 << "], " << d_in << "};\n";
    const std::string mag_n = "{" + num(nw - wb - 1) + "'d0, " + mag + "}";
    const std::string one_n = "(" + num(nw) + "'d1 << " + num(k) + ")";
    const std::string two_n = "(" + num(nw) + "'d1 << " + num(k + 1) + ")";
    if (!nearest) {
      b << "    " << den << " = {1'b0, " << mag << "};\n";
      b << "    " << num_r << " = " << neg << " ? " << one_n << " + " << mag_n << " - " << nw
        << "'d1 : " << one_n << ";\n";
    } else {
      b << "    " << den << " = {" << mag << ", 1'b0};\n";
      b << "    " << num_r << " = " << neg << " ? " << two_n << " + " << mag_n << " - " << nw
        << "'d1 : " << two_n << " + " << mag_n << ";\n";
    }
    b << "    " << rem << " = " << dw << "'d0;\n    " << quo << " = " << nw << "'d0;\n";
    b << "    for (i_" << name << " = " << nw - 1 << "; i_" << name << " >= 0; i_" << name
      << " = i_" << name << " - 1) begin\n";
    b << "      " << rem << " = {" << rem << "[" << dw - 2 << ":0], " << num_r << "[i_" << name
      << "]};\n";
    b << "      if (" << rem << " >= " << den << ") begin\n        " << rem << " = " << rem << " - "
      << den << ";\n        " << quo << "[i_" << name << "] = 1'b1;\n      end\n";
    b << "    end\n";
    const std::string quo_ext = "$signed({" + num(ew - nw) + "'d0, " + quo + "})";
    b << "    " << q << " = " << neg << " ? -" << quo_ext << " : " << quo_ext << ";\n";
    round_and_fit(b, q, r, f, ew, to.fraction_bits, to);
    b << "    if (" << mag << " == " << wb + 1 << "'d0) begin " << r << " = " << pow2(w - 1, ew)
      << " - " << ew << "'sd1; " << f << " = 1'b1; end\n";
    b << "  end\n";
    comb << b.str();
    comb << "  assign " << c << " = " << r << "[" << w - 1 << ":0];\n  assign " << co << " = " << f
         << ";\n";
    emit_result(v, c, co);
  }

  // The operation's result registered `latency` times: ready in its ready cycle.
  void emit_result(int v, const std::string& c, const std::string& co) {
    const std::size_t i = static_cast<std::size_t>(v - g.input_count());
    const int w = width[static_cast<std::size_t>(v)];
    const std::string range = w > 1 ? "[" + num(w - 1) + ":0] " : "";
    const std::uint32_t st = s.start[i];
    const bool flag = !is_bit(v);  // comparisons do not saturate
    for (std::uint32_t t = st + 1; t <= s.ready[i]; ++t) {
      decl << "  reg " << (w > 1 ? "signed " : "") << range << at(v, t) << ";\n";
      seq << "    " << at(v, t) << " <= " << (t == st + 1 ? c : at(v, t - 1)) << ";\n";
      if (!flag) continue;
      decl << "  reg " << ovf_at(v, t) << ";\n";
      seq << "    " << ovf_at(v, t) << " <= " << (t == st + 1 ? co : ovf_at(v, t - 1)) << ";\n";
    }
  }

  std::string run(const std::string& module_name) {
    plan();
    std::ostringstream ports, body;
    ports << "  input wire clk,\n  input wire in_valid";
    for (int v = 0; v < g.input_count(); ++v) {
      const int w = width[static_cast<std::size_t>(v)];
      ports << ",\n  input wire " << (w > 1 ? "signed [" + num(w - 1) + ":0] " : "") << "in_"
            << base(v);
      decl << "  wire " << (w > 1 ? "signed [" + num(w - 1) + ":0] " : "") << at(v, 0) << " = in_"
           << base(v) << ";\n";
    }
    std::vector<int> outputs;
    for (std::size_t i = 0; i < g.ops.size(); ++i)
      if (g.ops[i].output) outputs.push_back(g.input_count() + static_cast<int>(i));
    ports << ",\n  output wire out_valid";
    for (int v : outputs) {
      const int w = width[static_cast<std::size_t>(v)];
      ports << ",\n  output wire " << (w > 1 ? "signed [" + num(w - 1) + ":0] " : "") << "out_"
            << base(v);
    }
    std::set<int> classes;
    for (const GraphOp& op : g.ops)
      if (op.kind != K::less && op.kind != K::positive) classes.insert(static_cast<int>(op.signal));
    for (int cl : classes)
      ports << ",\n  output wire out_saturated_" << to_string(static_cast<FixedSignal>(cl));
    for (int v = 0; v < g.input_count(); ++v)
      carry(v);
    for (std::size_t i = 0; i < g.ops.size(); ++i) {
      op(i);
      const int v = g.input_count() + static_cast<int>(i);
      carry(v);
      if (!is_bit(v)) carry_ovf(v);
    }
    for (std::uint32_t t = 1; t <= depth; ++t) {
      decl << "  reg valid_s" << t << ";\n";
      seq << "    valid_s" << t << " <= " << (t == 1 ? "in_valid" : "valid_s" + num(t - 1))
          << ";\n";
    }
    std::ostringstream out;
    out << "// " << module_name << ": the " << g.name << " of rheosim's fixed-point datapath, "
        << depth << " cycles from in_valid to out_valid, a new input every cycle.\n"
        << "// Generated by `rheosim rtl` from the operator graph and its schedule at "
        << s.clock_hz << " Hz; formats as in the scenario (docs/rtl.md).\n"
        << "`default_nettype none\n"
        << "module " << module_name << " (\n"
        << ports.str() << "\n);\n"
        << decl.str() << comb.str() << "  always @(posedge clk) begin\n"
        << seq.str() << "  end\n";
    out << "  assign out_valid = " << (depth > 0 ? "valid_s" + num(depth) : "in_valid") << ";\n";
    for (int v : outputs)
      out << "  assign out_" << base(v) << " = " << at(v, depth) << ";\n";
    for (int cl : classes) {
      out << "  assign out_saturated_" << to_string(static_cast<FixedSignal>(cl)) << " = 1'b0";
      for (std::size_t i = 0; i < g.ops.size(); ++i)
        if (static_cast<int>(g.ops[i].signal) == cl && g.ops[i].kind != K::less &&
            g.ops[i].kind != K::positive)
          out << " | " << ovf_at(g.input_count() + static_cast<int>(i), depth);
      out << ";\n";
    }
    out << "endmodule\n`default_nettype wire\n";
    return out.str();
  }
};

}  // namespace

std::string verilog_port_name(const OperatorGraph& graph, int value) {
  const bool input = graph.is_input(value);
  const std::string name =
      input ? graph.inputs[static_cast<std::size_t>(value)].name : graph.op_of(value).name;
  const int c = input ? graph.inputs[static_cast<std::size_t>(value)].component
                      : graph.op_of(value).component;
  return c < 0 ? name : name + "_" + std::to_string(c);
}

std::uint64_t graph_dsp_tiles(const OperatorGraph& graph, const FixedPointConfig& fixed,
                              const DspShape& shape) {
  std::uint64_t tiles = 0;
  for (const GraphOp& op : graph.ops)
    if (op.kind == K::mul || op.kind == K::mul_negated) {
      const GraphOpWidths w = graph_op_widths(graph, op, fixed);
      tiles += dsp_tiles(w.a_bits, w.b_bits, shape);
    }
  return tiles;
}

std::string emit_circuit_verilog(const CircuitSchedule& schedule, const FixedPointConfig& fixed,
                                 const std::string& module_name) {
  Emitter e(schedule, fixed);
  return e.run(module_name);
}

std::string emit_element_circuit_verilog(const AcceleratorConfig& config) {
  AcceleratorConfig c = config;
  c.fixed_point.mode.overflow = Overflow::saturate;
  return emit_circuit_verilog(schedule_element_circuit(c, c.pipeline_depth_cycles), c.fixed_point,
                              "rheosim_element_circuit");
}

}  // namespace rheosim::hw
