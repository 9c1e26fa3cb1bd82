#pragma once

// The fixed-point element circuit, eight elements at a time with AVX-512 (F and DQ), for the
// common case: no operation saturates and no check fails. Each lane computes the exact value
// of every operation (products in int64 or 128 bits, sums in int64) and rounds it as the scalar
// kernels of hw/numerics/fixed_kernels.hpp do; anything those kernels would saturate, send to a
// 128-bit or general path, or report (a collapse, D outside (0, l)) marks the lane instead (an
// operation that the formats alone keep in range, by graph_value_bounds, is not tested at all). The
// caller then evaluates the whole group again with the scalar circuit, which gives the saturation
// counts and the failure in element order, so the outcome is that of the scalar circuit bit for
// bit.
//
// Only plain data crosses this header: the AVX-512 translation unit includes nothing with
// inline functions that other units could share (their copies compiled for AVX-512 could be
// the ones the linker keeps).

#include <cstddef>
#include <cstdint>

namespace rheosim::hw {

// A shift count as the vector shifts take it from memory: the low 64 bits of 16 bytes.
struct FixedShiftCount {
  alignas(16) std::int64_t bits[2] = {0, 0};
};

// A range the batch checks results against without comparisons: r is outside it where
// (r + offset) >> bits (logical) is not 0. A format's range [-2^(w-1), 2^(w-1)) has offset
// 2^(w-1) and w bits (64 bits: no check, the shift leaves 0); the one value 0 has both 0.
struct FixedRange {
  std::int64_t offset = 0;
  FixedShiftCount bits;
};

// a 2^scale_a +- b 2^scale_b (0..63 each; exact in int64), then rounded by `shift` into
// [min, max]: + half, >> shift where shift > 0; where shift < 0 (a destination finer than the
// operands), exact values beyond [lo, hi] saturate and the others are shifted left by -shift.
struct FixedBatchAdder {
  int scale_a = 0, scale_b = 0, shift = 0;
  std::int64_t half = 0, max = 0, min = 0;
  std::int64_t hi = 0, lo = 0;
  // Both scaled operands below 2^60 by their formats: neither the sum nor + half leaves int64.
  bool cannot_overflow = false;
  bool range_checked = true;  // false for a 64-bit destination: every int64 is in range
  // The element circuit's formats alone keep the result within the destination and every
  // partial sum within int64 (graph_value_bounds, hw/numerics/operator_graph.hpp): no test of
  // any kind is needed, for any data the memories can hold. Only the element batch's plan sets
  // it.
  bool bounded = false;
  FixedShiftCount by_scale_a, by_scale_b, by_shift;  // scale_a, scale_b, |shift|
  // [min, max], or for a left shift [lo, hi] before it, as a FixedRange.
  FixedRange range;
};

// The exact 128-bit a b rounded by `shift` (-63..126) into [min, max]: for 1..63, + half and
// >> shift in two 64-bit halves; from 64 on, + half_hi:half_lo and the high half >> (shift -
// 64); for 0 and below, a product that fits int64 and, shifted left by -shift, stays within
// [lo, hi] before the shift.
struct FixedBatchMultiplier {
  int shift = 1;
  std::int64_t half = 0, max = 0, min = 0;
  std::int64_t half_hi = 0, half_lo = 0;
  std::int64_t hi = 0, lo = 0;
  bool range_checked = true;  // false for a 64-bit destination
  // The element circuit's formats alone keep the rounded product within the destination
  // (graph_value_bounds): no test of any kind is needed. Only the element batch's plan sets it.
  bool bounded = false;
  // Every product of the operands the batch keeps, plus half, lies within int64 (shifts 1..63,
  // set by fixed_batch_product_bounds): the product is one 64-bit multiply and its rounding one
  // add and one arithmetic shift, where the IFMA form takes a dozen instructions.
  bool exact_in_int64 = false;
  // Else, where not 0: the product is exact in int64 for any b up to b_limit in magnitude (the
  // first operand being a column of constants, fixed_batch_operand_limit), and the batch takes
  // the 64-bit multiply where every lane's b is found within it.
  std::int64_t b_limit = 0;
  // The IFMA form (AVX-512 IFMA's 52-bit multiply-adds of the operands' magnitudes, shifts
  // 1..104): 0 not taken; 1 where every lane's operands are found below 2^52; 2 always, the
  // operands' formats being at most 52 bits wide or their bounds below 2^52
  // (fixed_batch_product_bounds). It rounds magnitudes: 2^shift - 1 - half for
  // a negative product, max the bound of either sign (a negative product of exactly |min| is
  // marked, though it fits); from shift 40 down the high digit is bounded by 2^(shift + 11) for
  // the shifted sum to stay within 64 bits.
  int ifma = 0;
  std::int64_t half_negative = 0, high_limit = 0;
  // Shifts of 64 on (to 104): the biases' digits from 2^52 on, added to h (half and
  // half_negative are then their low 52 bits).
  std::int64_t half_high = 0, half_negative_high = 0;
  // [min, max], or for a left shift [lo, hi] before it, as a FixedRange.
  FixedRange range;
  FixedShiftCount by_shift, by_52_less_shift, by_shift_less_52, by_64_less_shift, by_shift_less_64,
      by_minus_shift;
};

// The formats of one datapath configuration as the batch needs them; `usable` is false where
// a format falls outside what the batch handles (then the scalar circuit does everything).
struct FixedElementBatchPlan {
  bool usable = false;
  bool avx2_usable = false;  // and the AVX2 batch's shapes: every product shifted by 1..63
  bool nearest = true;       // rounding: nearest (ties up) or truncate
  // One operator per operation of the element circuit's graph (hw/numerics/operator_graph.hpp),
  // each in its own formats: position_difference d, velocity_difference dv, intermediate_sum
  // length_squared, d_dot_dv_sum, drive_sum; length_difference voigt_length,
  // stretch_difference; d_squared_product d_squared, d_dv_product, length_rate_product,
  // force_over_length_product; spring_product spring_term, damping_product,
  // damper_rate_product, force_magnitude_product; force_output force_terms.
  FixedBatchAdder position_difference, velocity_difference, intermediate_sum, length_difference;
  FixedBatchAdder d_dot_dv_sum, drive_sum, stretch_difference;
  FixedBatchMultiplier d_squared_product, spring_product, force_output;
  FixedBatchMultiplier d_dv_product, length_rate_product, force_over_length_product,
      damping_product, damper_rate_product, force_magnitude_product;
  // sqrt(a): floor(sqrt(a 2^root_shift)) (0 <= root_shift <= 126) carrying root_extra_bits
  // more bits than the result, rounded, at most root_max.
  int root_shift = 0, root_extra_bits = 0;
  double root_scale = 1;  // 2^root_shift
  std::int64_t root_max = 0;
  // 1 / b: 2^k / b (0 <= k <= 126), rounded, at most reciprocal_max; candidates from
  // reciprocal_limit on are marked (2^62 where k <= 112, whose remainders stay exact in int64;
  // else 2^50).
  double reciprocal_numerator = 1;  // 2^k
  double reciprocal_limit = 0x1p50;
  std::int64_t reciprocal_numerator_hi = 0, reciprocal_numerator_lo = 0;
  std::int64_t reciprocal_max = 0;
  std::int64_t min_length = 0;  // in the format of l: l below it is a collapse
};

struct FixedPointConfig;
// The plan for a configuration's formats and rounding (min_length is the caller's: 0 here).
FixedElementBatchPlan make_fixed_element_batch_plan(const FixedPointConfig& fixed);

// The datapath's tables as the batch reads them: x and v, with one value after the last
// point's (the AVX-512 batch loads four values a point); per element the offsets 3 start and
// 3 end of its points' first components, its material's constants (copied per element, so that they
// are loaded rather than gathered), its natural length and its damper length.
struct FixedElementBatchData {
  const std::int64_t* x = nullptr;
  const std::int64_t* v = nullptr;
  const std::int32_t* start3 = nullptr;
  const std::int32_t* end3 = nullptr;
  const std::int64_t* k1 = nullptr;
  const std::int64_t* c1 = nullptr;
  const std::int64_t* c2 = nullptr;
  const std::int64_t* inv_c1_plus_c2 = nullptr;
  const std::int64_t* natural_length = nullptr;
  const std::int64_t* damper = nullptr;
};

// Whether this processor runs fixed_element_batch_avx512 (AVX-512 F and DQ), and
// fixed_element_batch_avx512_ifma (and IFMA).
bool fixed_element_batch_available();
bool fixed_element_batch_ifma_available();

// Elements k .. k + 7: their force terms into terms[3 e + c] and damper rates into rate[e]
// (e = 0..7), and a bit for each lane that needs the scalar circuit (whose outputs are then not
// the circuit's); 0 when all eight are done. The caller keeps the rates only then, so that a
// group the scalar circuit stops in leaves the rates after the failure as they were; the terms
// may be the datapath's own (read only by the pass's sums, which a failed pass never reaches).
unsigned fixed_element_batch_avx512(const FixedElementBatchPlan& plan,
                                    const FixedElementBatchData& data, std::size_t k,
                                    std::int64_t terms[24], std::int64_t rate[8]);
// The same results, its products of operands below 2^52 from AVX-512 IFMA's 52-bit
// multiply-adds (about half the instructions of four 32-bit partial products).
unsigned fixed_element_batch_avx512_ifma(const FixedElementBatchPlan& plan,
                                         const FixedElementBatchData& data, std::size_t k,
                                         std::int64_t terms[24], std::int64_t rate[8]);
// Elements k .. k + 15 as two groups of eight evaluated side by side (their dependency chains
// overlap): terms[24 g + 3 e + c], rate[8 g + e], and the marks of group g in bits 8 g ...
unsigned fixed_element_batch_pair_avx512(const FixedElementBatchPlan& plan,
                                         const FixedElementBatchData& data, std::size_t k,
                                         std::int64_t terms[48], std::int64_t rate[16]);
unsigned fixed_element_batch_pair_avx512_ifma(const FixedElementBatchPlan& plan,
                                              const FixedElementBatchData& data, std::size_t k,
                                              std::int64_t terms[48], std::int64_t rate[16]);

// The same eight and sixteen elements with AVX2 (two and four groups of four lanes), for
// processors without AVX-512, where the plan is avx2_usable; their root and reciprocal mark
// candidates from 2^50 on, they test every operation (`bounded` is not read), and the node
// update, damper update and sums stay scalar.
bool fixed_element_batch_avx2_available();
unsigned fixed_element_batch_avx2(const FixedElementBatchPlan& plan,
                                  const FixedElementBatchData& data, std::size_t k,
                                  std::int64_t terms[24], std::int64_t rate[8]);
unsigned fixed_element_batch_pair_avx2(const FixedElementBatchPlan& plan,
                                       const FixedElementBatchData& data, std::size_t k,
                                       std::int64_t terms[48], std::int64_t rate[16]);

// The node update's operators (FixedDatapath::node_update) for the batch below.
struct FixedNodeBatchPlan {
  bool usable = false;
  FixedBatchAdder accumulator_sum, velocity_sum, position_sum, damper_sum;
  FixedBatchMultiplier velocity_increment, position_increment, damper_increment;
};
FixedNodeBatchPlan make_fixed_node_batch_plan(const FixedPointConfig& fixed);

// The free points' update for points i .. i + 7 (components 3 i .. 3 i + 23): where moves[j]
// is 1, v += (dt/m) (F + F_ext) and x += dt v with the new v; where it is 0 (fixed points)
// nothing changes. 0 when done; otherwise a bit for each of the three vectors of eight
// components in which something would saturate, and x and v are left as they were.
unsigned fixed_point_update_batch_avx512(const FixedNodeBatchPlan& plan, std::int64_t* x,
                                         std::int64_t* v, const std::int64_t* force,
                                         const std::int64_t* external,
                                         const std::int64_t* dt_over_m, const std::int64_t* moves,
                                         std::int64_t dt, std::size_t i);
// D += dt Ddot for elements begin .. end - 1, eight at a time, up to the first group of eight
// in which something would saturate (left as it was); returns where it stopped: that group's
// first element, or the first of the fewer than eight after the last group.
std::size_t fixed_damper_update_avx512(const FixedNodeBatchPlan& plan, std::int64_t* damper,
                                       const std::int64_t* damper_rate, std::int64_t dt,
                                       std::size_t begin, std::size_t end);
// The same two with products of operands below 2^52 from IFMA (where the processor has it).
unsigned fixed_point_update_batch_avx512_ifma(const FixedNodeBatchPlan& plan, std::int64_t* x,
                                              std::int64_t* v, const std::int64_t* force,
                                              const std::int64_t* external,
                                              const std::int64_t* dt_over_m,
                                              const std::int64_t* moves, std::int64_t dt,
                                              std::size_t i);
std::size_t fixed_damper_update_avx512_ifma(const FixedNodeBatchPlan& plan, std::int64_t* damper,
                                            const std::int64_t* damper_rate, std::int64_t dt,
                                            std::size_t begin, std::size_t end);

// The fabric's sums of points begin .. end - 1 where no partial sum can saturate. Point i's
// terms, 3 components from terms + offsets[j] (terms has one more value after its last
// term's: the lanes load four), are added for j in [start[2 i], start[2 i + 1]) (the elements
// it ends) and subtracted for j in [start[2 i + 1], start[2 i + 2]) (those it starts), each
// rounded into the accumulator where it has fewer fraction bits than the force
// ((+-t + round_half) >> round_bits, as every adder of the fabric rounds it). The sum is exact
// when the magnitudes add up to at most `limit` per component (then no order of addition
// saturates, and the adders' sums in any order are that sum); shifted left by scale_bits
// (where the accumulator has more fraction bits) it goes to force[3 i + c]. Points whose
// magnitudes exceed it, or with a term of 2^62 or more where terms are rounded, are written to
// misfits (in order), not to force; returns their number.
// With `checked` false the caller has bounded every point's sum itself (the largest term's
// magnitude, rounded, times the most terms at a point, within `limit`): no magnitudes are kept
// and no point is a misfit.
struct FixedPointSums {
  std::uint64_t limit = 0;
  int scale_bits = 0, round_bits = 0;
  std::int64_t round_half = 0;
  bool checked = true;
};
// The sums' settings for terms in `force` summed into `accumulator` (the datapath's own).
struct FixedFormat;
enum class Rounding;
FixedPointSums make_fixed_point_sums(const FixedFormat& force, const FixedFormat& accumulator,
                                     Rounding rounding);
// Whether the sums need no checks: the largest term's magnitude (`largest`), rounded into the
// accumulator where that is coarser (at most ((t + half) >> bits) + 1), times the most terms
// at a point within the limit, and below 2^62, where the rounding's bias cannot wrap a term.
bool fixed_point_sums_bounded(const FixedPointSums& sums, std::uint64_t largest,
                              std::uint32_t most_terms);
std::size_t fixed_point_sums_avx512(const FixedPointSums& sums, const std::uint32_t* start,
                                    const std::uint32_t* offsets, const std::int64_t* terms,
                                    std::size_t begin, std::size_t end, std::int64_t* force,
                                    std::uint32_t* misfits);

// to[j] = double(from[j]) * resolution for j < count: the datapath's view for the lock-step
// checker, the same two IEEE operations per value as the scalar loop (round to nearest).
void fixed_widen_avx512(const std::int64_t* from, std::size_t count, double resolution, double* to);

// The largest |values[j]| (as an unsigned magnitude: 2^63 for INT64_MIN) over j < count.
std::uint64_t fixed_max_magnitude_avx512(const std::int64_t* values, std::size_t count);

// The batch's square root and reciprocal of the intermediate format alone, for tests that aim
// at their boundaries (roots halfway between units, exact quotients): out[e] for lane e, and a
// bit for each lane that needs the scalar kernel.
struct FixedFormat;
enum class Rounding;
// a + b and a b from `fa` and `fb` into `to` as the batch computes them; clear `usable` where
// the batch cannot.
FixedBatchAdder make_fixed_batch_adder(const FixedFormat& fa, const FixedFormat& fb,
                                       const FixedFormat& to, Rounding rounding, bool& usable);
struct FixedFormat;
enum class Rounding;
FixedBatchMultiplier make_fixed_batch_multiplier(const FixedFormat& fa, const FixedFormat& fb,
                                                 const FixedFormat& to, Rounding rounding,
                                                 bool& usable);
// The operands' magnitudes being at most largest_a and largest_b (in the lanes the batch keeps):
// sets k.exact_in_int64 where the shift is 1..63 and largest_a largest_b + half < 2^63, so that
// no exact product, nor its rounding's sum, leaves int64; and takes the IFMA form without its
// test of each lane (ifma 2 for 1) where both are below 2^52.
void fixed_batch_product_bounds(FixedBatchMultiplier& k, std::uint64_t largest_a,
                                std::uint64_t largest_b);
// Sets k.b_limit where k is not exact_in_int64 (shifts 1..63): the largest |b| for which
// largest_a |b| + half < 2^63.
void fixed_batch_operand_limit(FixedBatchMultiplier& k, std::uint64_t largest_a);
// The batch's multiplier alone (both builds), for tests of every shift and operand size.
unsigned fixed_batch_multiply_avx512(const FixedBatchMultiplier& k, const std::int64_t a[8],
                                     const std::int64_t b[8], std::int64_t out[8]);
unsigned fixed_batch_multiply_avx512_ifma(const FixedBatchMultiplier& k, const std::int64_t a[8],
                                          const std::int64_t b[8], std::int64_t out[8]);
// The batch's adder alone: a + b (or a - b) in each lane, and a bit for each lane it marks.
unsigned fixed_batch_add_avx512(const FixedBatchAdder& k, const std::int64_t a[8],
                                const std::int64_t b[8], bool subtract, std::int64_t out[8]);
unsigned fixed_batch_square_root_avx512(const FixedElementBatchPlan& plan, const std::int64_t a[8],
                                        std::int64_t out[8]);
unsigned fixed_batch_reciprocal_avx512(const FixedElementBatchPlan& plan, const std::int64_t b[8],
                                       std::int64_t out[8]);
unsigned fixed_batch_square_root_avx512_ifma(const FixedElementBatchPlan& plan,
                                             const std::int64_t a[8], std::int64_t out[8]);
unsigned fixed_batch_reciprocal_avx512_ifma(const FixedElementBatchPlan& plan,
                                            const std::int64_t b[8], std::int64_t out[8]);
// The AVX2 batch's operators alone (two groups of four lanes), for the same tests.
unsigned fixed_batch_multiply_avx2(const FixedBatchMultiplier& k, const std::int64_t a[8],
                                   const std::int64_t b[8], std::int64_t out[8]);
unsigned fixed_batch_add_avx2(const FixedBatchAdder& k, const std::int64_t a[8],
                              const std::int64_t b[8], bool subtract, std::int64_t out[8]);
unsigned fixed_batch_square_root_avx2(const FixedElementBatchPlan& plan, const std::int64_t a[8],
                                      std::int64_t out[8]);
unsigned fixed_batch_reciprocal_avx2(const FixedElementBatchPlan& plan, const std::int64_t b[8],
                                     std::int64_t out[8]);

}  // namespace rheosim::hw
