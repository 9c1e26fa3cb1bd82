#include "sw/driver/accelerator_driver.hpp"

#include <cstdio>

#include <numeric>
#include <sstream>

#include "sw/util/format.hpp"

namespace rheosim {

using namespace device;

namespace {

std::string hex(std::uint64_t v) {
  std::ostringstream os;
  os << "0x" << std::hex << v;
  return os.str();
}

constexpr std::uint64_t align(std::uint64_t v, std::uint64_t to) {
  return (v + to - 1) / to * to;
}

}  // namespace

AcceleratorDriver::AcceleratorDriver(DeviceBus& bus, DeviceMap map) : bus_(bus), map_(map) {}

const DeviceInfo& AcceleratorDriver::probe() {
  const std::uint32_t id = bus_.read32(map_.registers + reg::kId);
  if (id != kDeviceId)
    throw DriverError("no rheosim accelerator at " + hex(map_.registers) + ": ID register reads " +
                          hex(id) + ", expected " + hex(kDeviceId),
                      ErrorCode::none, -1);
  info_.real_bytes = bus_.read32(map_.registers + reg::kFormat);
  info_.hazards.units = bus_.read32(map_.registers + reg::kElementUnits);
  info_.hazards.initiation_interval = bus_.read32(map_.registers + reg::kInitiationInterval);
  info_.hazards.adder_latency_cycles = bus_.read32(map_.registers + reg::kAdderLatency);
  info_.hazards.banks = bus_.read32(map_.registers + reg::kBanks);
  info_.point_capacity = bus_.read32(map_.registers + reg::kPointCapacity);
  info_.element_capacity = bus_.read32(map_.registers + reg::kElementCapacity);
  info_.material_capacity = bus_.read32(map_.registers + reg::kMaterialCapacity);
  if (info_.real_bytes != 8 && info_.real_bytes != 4)
    throw DriverError("accelerator reports an unknown number format (" +
                          std::to_string(info_.real_bytes) + " bytes per real)",
                      ErrorCode::none, -1);
  probed_ = true;
  return info_;
}

void AcceleratorDriver::load(const Scenario& scenario, const StepRules& rules, ElementOrder order,
                             const MotionState& state, std::int64_t max_run_steps) {
  if (!probed_) probe();
  const unsigned rb = info_.real_bytes;
  points_ = scenario.object.node_count();
  elements_ = scenario.object.element_count();
  max_run_steps_ = std::max<std::int64_t>(1, max_run_steps);
  // Points must fit; an element table beyond local memory is streamed from DRAM by the
  // device each force pass (it sits in DRAM anyway).
  if (points_ > info_.point_capacity)
    throw DriverError("the object's " + std::to_string(points_) +
                          " points do not fit the accelerator's point memory (" +
                          std::to_string(info_.point_capacity) + " points)",
                      ErrorCode::bad_configuration, -1);
  probe_points_ = scenario.indenter ? scenario.indenter->nodes : std::vector<NodeId>{};
  const ElementTable table = make_element_table(scenario.object);
  if (table.materials.size() > info_.material_capacity)
    throw DriverError("the object's " + std::to_string(table.materials.size()) +
                          " distinct materials do not fit the accelerator's material memory (" +
                          std::to_string(info_.material_capacity) + ")",
                      ErrorCode::bad_configuration, -1);

  // DRAM layout: one region per table, 64-byte aligned.
  std::uint64_t at = map_.dram;
  auto region = [&](std::uint64_t bytes) {
    const std::uint64_t start = at;
    at = align(at + std::max<std::uint64_t>(bytes, 1), 64);
    return start;
  };
  layout_.elements = region(elements_ * element_record_bytes(rb));
  layout_.materials = region(table.materials.size() * material_record_bytes(rb));
  layout_.points = region(points_ * point_record_bytes(rb));
  layout_.state = region(points_ * state_record_bytes(rb));
  layout_.damper = region(elements_ * rb);
  layout_.external = region(points_ * 3 * rb);
  layout_.forces = region(points_ * 3 * rb);
  layout_.damper_rate = region(elements_ * rb);
  layout_.drive = region(static_cast<std::uint64_t>(max_run_steps_) * drive_record_bytes(rb));
  layout_.probe_list = region(probe_points_.size() * 4);
  layout_.probe = region(probe_points_.size() * probe_record_bytes(rb));
  dram_used_ = at - map_.dram;
  if (dram_used_ > map_.dram_bytes)
    throw DriverError("the tables need " + std::to_string(dram_used_) + " bytes of DRAM, only " +
                          std::to_string(map_.dram_bytes) + " are mapped",
                      ErrorCode::bad_configuration, -1);

  if (order == ElementOrder::colored) {
    order_ = colored_element_order(table.elements, points_, info_.hazards);
  } else {
    order_.resize(elements_);
    std::iota(order_.begin(), order_.end(), 0u);
  }

  buffer_.clear();
  for (std::uint32_t k : order_) {
    const ElementRecord& e = table.elements[k];
    encode(ElementTableRecord{e.start, e.end, e.material, e.natural_length}, rb, buffer_);
  }
  bus_.compute(elements_ * 5, buffer_.size());
  bus_.write_block(layout_.elements, buffer_.data(), buffer_.size());

  buffer_.clear();
  for (const MaterialParams& m : table.materials)
    encode(MaterialTableRecord{m.k1, m.c1, m.c2, m.inv_c1_plus_c2}, rb, buffer_);
  bus_.write_block(layout_.materials, buffer_.data(), buffer_.size());

  buffer_.clear();
  for (std::size_t i = 0; i < points_; ++i) {
    PointTableRecord record;
    record.mass_kg = scenario.object.mass_kg[i];
    for (int c = 0; c < 3; ++c)
      record.x0[c] = scenario.object.position[i][c];
    const PointKind kind = rules.kinds()[i];
    record.mode = kind == PointKind::fixed    ? PointMode::fixed
                  : kind == PointKind::driven ? PointMode::driven
                                              : PointMode::free;
    encode(record, rb, buffer_);
  }
  bus_.compute(points_ * 6, buffer_.size());
  bus_.write_block(layout_.points, buffer_.data(), buffer_.size());

  buffer_.clear();
  for (NodeId i : probe_points_)
    put_u32(buffer_, i);
  if (!buffer_.empty()) bus_.write_block(layout_.probe_list, buffer_.data(), buffer_.size());

  write_state(state);
  write_external(rules.external_forces());

  const std::uint64_t r = map_.registers;
  bus_.write32(r + reg::kPointCount, static_cast<std::uint32_t>(points_));
  bus_.write32(r + reg::kElementCount, static_cast<std::uint32_t>(elements_));
  bus_.write32(r + reg::kProbeCount, static_cast<std::uint32_t>(probe_points_.size()));
  bus_.write32(r + reg::kMaterialCount, static_cast<std::uint32_t>(table.materials.size()));
  bus_.write64(r + reg::kDt, double_bits(scenario.time.dt_s));
  dt_s_ = scenario.time.dt_s;
  double shortest = 0.0;
  for (std::size_t k = 0; k < elements_; ++k) {
    const double l = scenario.object.initial_length(k);
    shortest = k == 0 ? l : std::min(shortest, l);
  }
  bus_.write64(r + reg::kMinLength, double_bits(scenario.limits.min_length_ratio * shortest));
  const Vec3 dir = scenario.indenter ? scenario.indenter->direction : Vec3::Zero();
  for (int c = 0; c < 3; ++c)
    bus_.write64(r + reg::kDriveDirection + 8 * c, double_bits(dir[c]));
  const std::pair<std::uint64_t, std::uint64_t> addresses[] = {
      {reg::kElementTable, layout_.elements}, {reg::kMaterialTable, layout_.materials},
      {reg::kPointTable, layout_.points},     {reg::kStateTable, layout_.state},
      {reg::kDamperTable, layout_.damper},    {reg::kExternalTable, layout_.external},
      {reg::kForceTable, layout_.forces},     {reg::kDamperRateTable, layout_.damper_rate},
      {reg::kDriveTable, layout_.drive},      {reg::kProbeList, layout_.probe_list},
      {reg::kProbeTable, layout_.probe}};
  for (const auto& [offset, address] : addresses)
    bus_.write64(r + offset, address);
  bus_.write32(r + reg::kIrqEnable, kIrqDone | kIrqError);
  execute(Command::load, "LOAD");
}

void AcceleratorDriver::write_reals(std::uint64_t address, const std::vector<double>& values) {
  buffer_.clear();
  for (double v : values)
    put_real(buffer_, v, info_.real_bytes);
  bus_.compute(values.size(), buffer_.size());
  bus_.write_block(address, buffer_.data(), buffer_.size());
}

void AcceleratorDriver::write_state(const MotionState& state) {
  const unsigned rb = info_.real_bytes;
  buffer_.clear();
  for (std::size_t i = 0; i < points_; ++i) {
    StateRecord record;
    for (int c = 0; c < 3; ++c) {
      record.x[c] = state.x[i][c];
      record.v[c] = state.v[i][c];
    }
    encode(record, rb, buffer_);
  }
  bus_.compute(points_ * 6, buffer_.size());
  bus_.write_block(layout_.state, buffer_.data(), buffer_.size());
  std::vector<double> damper(elements_);
  for (std::size_t pos = 0; pos < elements_; ++pos)
    damper[pos] = state.damper_length[order_[pos]];
  write_reals(layout_.damper, damper);
}

void AcceleratorDriver::write_external(const std::vector<Vec3>& external) {
  std::vector<double> flat;
  flat.reserve(3 * points_);
  for (const Vec3& f : external)
    flat.insert(flat.end(), f.data(), f.data() + 3);
  write_reals(layout_.external, flat);
}

void AcceleratorDriver::run(std::int64_t steps, const std::vector<DrivenMotion>* drive,
                            const std::vector<Vec3>* external) {
  if (steps <= 0) return;
  if (steps > 0xFFFFFFFF)
    throw DriverError(
        "a run of " + std::to_string(steps) + " steps does not fit the STEPS register",
        ErrorCode::none, -1);
  const bool driving = drive != nullptr;
  if (driving && (static_cast<std::int64_t>(drive->size()) != steps || steps > max_run_steps_))
    throw DriverError("a driven run of " + std::to_string(steps) +
                          " steps needs as many drive records, at most " +
                          std::to_string(max_run_steps_) + " (the drive table's size)",
                      ErrorCode::none, -1);
  const std::uint64_t r = map_.registers;
  std::uint32_t flags = driving ? kDriveEnable : 0;
  if (external) {
    write_external(*external);
    flags |= kExternalDirty;
  }
  if (driving) {
    buffer_.clear();
    for (const DrivenMotion& m : *drive)
      encode(DriveRecord{m.displacement_end_m, m.speed_m_per_s}, info_.real_bytes, buffer_);
    bus_.write_block(layout_.drive, buffer_.data(), buffer_.size());
  }
  // The device clears kExternalDirty once it has read the table.
  if (flags != flags_) bus_.write32(r + reg::kFlags, flags);
  flags_ = flags & ~kExternalDirty;
  bus_.write32(r + reg::kSteps, static_cast<std::uint32_t>(steps));
  execute(Command::run, "RUN");
}

void AcceleratorDriver::read_probe(std::vector<Vec3>& positions, std::vector<Vec3>& forces) {
  const unsigned rb = info_.real_bytes;
  const std::size_t n = probe_points_.size();
  buffer_.resize(n * probe_record_bytes(rb));
  positions.resize(n);
  forces.resize(n);
  if (n == 0) return;
  bus_.read_block(layout_.probe, buffer_.data(), buffer_.size());
  for (std::size_t j = 0; j < n; ++j) {
    const auto record = decode<ProbeRecord>(buffer_.data(), j, rb);
    for (int c = 0; c < 3; ++c) {
      positions[j][c] = record.x[c];
      forces[j][c] = record.force[c];
    }
  }
  bus_.compute(6 * n, buffer_.size());
}

void AcceleratorDriver::evaluate(const MotionState& state, Rates& rates) {
  const unsigned rb = info_.real_bytes;
  write_state(state);
  execute(Command::evaluate, "EVALUATE");
  buffer_.resize(points_ * 3 * rb);
  bus_.read_block(layout_.forces, buffer_.data(), buffer_.size());
  rates.force.resize(points_);
  for (std::size_t i = 0; i < points_; ++i)
    for (int c = 0; c < 3; ++c)
      rates.force[i][c] = get_real(buffer_.data() + (3 * i + c) * rb, rb);
  buffer_.resize(elements_ * rb);
  bus_.read_block(layout_.damper_rate, buffer_.data(), buffer_.size());
  rates.damper_rate.resize(elements_);
  for (std::size_t pos = 0; pos < elements_; ++pos)
    rates.damper_rate[order_[pos]] = get_real(buffer_.data() + pos * rb, rb);
  bus_.compute(3 * points_ + elements_, (3 * points_ + elements_) * rb);
}

MotionState AcceleratorDriver::store() {
  const unsigned rb = info_.real_bytes;
  execute(Command::store, "STORE");
  MotionState s;
  s.x.resize(points_);
  s.v.resize(points_);
  s.damper_length.resize(elements_);
  buffer_.resize(points_ * state_record_bytes(rb));
  bus_.read_block(layout_.state, buffer_.data(), buffer_.size());
  for (std::size_t i = 0; i < points_; ++i) {
    const auto record = decode<StateRecord>(buffer_.data(), i, rb);
    for (int c = 0; c < 3; ++c) {
      s.x[i][c] = record.x[c];
      s.v[i][c] = record.v[c];
    }
  }
  buffer_.resize(elements_ * rb);
  bus_.read_block(layout_.damper, buffer_.data(), buffer_.size());
  for (std::size_t pos = 0; pos < elements_; ++pos)
    s.damper_length[order_[pos]] = get_real(buffer_.data() + pos * rb, rb);
  return s;
}

std::int64_t AcceleratorDriver::device_steps() {
  return static_cast<std::int64_t>(bus_.read64(map_.registers + reg::kStepCounter));
}

void AcceleratorDriver::execute(Command command, const char* what) {
  const std::uint64_t r = map_.registers;
  bus_.write32(r + reg::kControl, static_cast<std::uint32_t>(command) | kStart);
  // The interrupt says the command ended; the status says how.
  std::uint32_t status = 0;
  while (true) {
    bus_.wait_for_interrupt();
    const std::uint32_t pending = bus_.read32(r + reg::kIrqStatus);
    bus_.write32(r + reg::kIrqStatus, pending);
    status = bus_.read32(r + reg::kStatus);
    if (!(status & kBusy)) break;
  }
  if (status & kError) {
    const auto code = static_cast<ErrorCode>(bus_.read32(r + reg::kErrorCode));
    const std::uint32_t index = bus_.read32(r + reg::kErrorIndex);
    const std::uint64_t address = bus_.read64(r + reg::kErrorAddress);
    const std::uint32_t detail = bus_.read32(r + reg::kErrorDetail);
    const auto steps = static_cast<std::int64_t>(bus_.read64(r + reg::kStepCounter));
    throw DriverError(describe_error(code, index, address, detail, steps, what), code, steps);
  }
}

std::string AcceleratorDriver::describe_error(ErrorCode code, std::uint32_t index,
                                              std::uint64_t address, std::uint32_t detail,
                                              std::int64_t steps, const char* what) const {
  std::string message = std::string("accelerator ") + what + " failed: " + to_string(code);
  auto element = [&] {
    return "element " + std::to_string(index < order_.size() ? order_[index] : index) +
           " (table position " + std::to_string(index) + ")";
  };
  switch (code) {
    case ErrorCode::bus_error:
      message += " at address " + hex(address) + "; no data from the failed transfer was used";
      break;
    case ErrorCode::element_collapsed:
    case ErrorCode::damper_out_of_range:
      message += ": " + element();
      break;
    case ErrorCode::fixed_overflow: {
      // The step counter counts the steps done since LOAD: the failing one is the next.
      const auto signal = static_cast<FixedSignal>(detail & 0xFF);
      const auto subject = static_cast<ErrorSubject>((detail >> 8) & 0xFF);
      message += std::string(" of signal '") + to_string(signal) + "' (accelerator.fixed_point." +
                 to_string(signal) + ") at ";
      message += subject == ErrorSubject::element
                     ? element()
                     : std::string(to_string(subject)) + " " + std::to_string(index);
      char when[64];
      std::snprintf(when, sizeof when, ", in step %lld (t = %.9g s)", static_cast<long long>(steps),
                    static_cast<double>(steps) * dt_s_);
      message += when;
      message += "; widen that format or use overflow = saturate";
      break;
    }
    case ErrorCode::non_finite:
      message += ": point " + std::to_string(index);
      break;
    default:
      break;
  }
  return message;
}

}  // namespace rheosim
