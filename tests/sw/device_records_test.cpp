// The device ABI's table records: sizes and byte images against the layouts the ABI documents
// (sw/device/device_abi.hpp), written out by hand here, and round trips in both real sizes.

#include <cstring>

#include <gtest/gtest.h>

#include "sw/device/device_abi.hpp"

namespace rheosim::device {
namespace {

using Bytes = std::vector<std::uint8_t>;

// Little-endian bytes of a float64 or float32.
template <class Float>
Bytes le(Float v) {
  std::uint64_t bits = 0;
  std::memcpy(&bits, &v, sizeof v);
  Bytes b;
  for (std::size_t i = 0; i < sizeof v; ++i)
    b.push_back(static_cast<std::uint8_t>(bits >> (8 * i)));
  return b;
}
Bytes cat(std::initializer_list<Bytes> parts) {
  Bytes all;
  for (const Bytes& p : parts)
    all.insert(all.end(), p.begin(), p.end());
  return all;
}

TEST(DeviceRecords, SizesAreTheDocumentedLayouts) {
  for (unsigned rb : {8u, 4u}) {
    EXPECT_EQ(element_record_bytes(rb), 4 * 4 + rb);  // 3 u32, a reserved u32, a real
    EXPECT_EQ(material_record_bytes(rb), 4 * rb);
    EXPECT_EQ(point_record_bytes(rb), 4 * rb + 8);
    EXPECT_EQ(state_record_bytes(rb), 6 * rb);
    EXPECT_EQ(drive_record_bytes(rb), 2 * rb);
    EXPECT_EQ(probe_record_bytes(rb), 6 * rb);
  }
  static_assert(record_bytes<ElementTableRecord>(8) == 24, "sizes are compile-time constants");
}

TEST(DeviceRecords, AnElementRecordIsItsDocumentedBytes) {
  Bytes out;
  encode(ElementTableRecord{1, 0x01020304, 7, 0.5}, 8, out);
  const Bytes want = cat({{1, 0, 0, 0}, {4, 3, 2, 1}, {7, 0, 0, 0}, {0, 0, 0, 0}, le(0.5)});
  EXPECT_EQ(out, want);
  const auto back = decode<ElementTableRecord>(want.data(), 0, 8);
  EXPECT_EQ(back.start, 1u);
  EXPECT_EQ(back.end, 0x01020304u);
  EXPECT_EQ(back.material, 7u);
  EXPECT_EQ(back.natural_length_m, 0.5);
}

TEST(DeviceRecords, APointRecordInFloat32IsItsDocumentedBytes) {
  PointTableRecord p;
  p.mass_kg = 1.0;
  p.x0[0] = 2.0;
  p.x0[1] = -1.0;
  p.x0[2] = 0.1;  // not a float: rounds to nearest
  p.mode = PointMode::driven;
  Bytes out;
  encode(p, 4, out);
  EXPECT_EQ(out, cat({le(1.0f), le(2.0f), le(-1.0f), le(0.1f), {2, 0, 0, 0}, {0, 0, 0, 0}}));
  const auto back = decode<PointTableRecord>(out.data(), 0, 4);
  EXPECT_EQ(back.x0[2], static_cast<double>(0.1f));
  EXPECT_EQ(back.mode, PointMode::driven);
}

TEST(DeviceRecords, MaterialStateDriveAndProbeRecordsAreTheirDocumentedBytes) {
  Bytes out;
  encode(MaterialTableRecord{1.0, 2.0, 3.0, 0.2}, 8, out);
  EXPECT_EQ(out, cat({le(1.0), le(2.0), le(3.0), le(0.2)}));
  out.clear();
  encode(StateRecord{{1, 2, 3}, {-1, -2, -3}}, 8, out);
  EXPECT_EQ(out, cat({le(1.0), le(2.0), le(3.0), le(-1.0), le(-2.0), le(-3.0)}));
  out.clear();
  encode(DriveRecord{-0.001, 0.5}, 4, out);  // displacement, then speed
  EXPECT_EQ(out, cat({le(-0.001f), le(0.5f)}));
  out.clear();
  encode(ProbeRecord{{1, 2, 3}, {4, 5, 6}}, 4, out);  // positions, then forces
  EXPECT_EQ(out, cat({le(1.0f), le(2.0f), le(3.0f), le(4.0f), le(5.0f), le(6.0f)}));
}

TEST(DeviceRecords, RecordsOfATableRoundTripInOrder) {
  for (unsigned rb : {8u, 4u}) {
    Bytes table;
    for (int k = 0; k < 5; ++k) {
      StateRecord s;
      for (int c = 0; c < 3; ++c) {
        s.x[c] = 0.25 * k + c;  // exact in float32 too
        s.v[c] = -0.5 * k - c;
      }
      encode(s, rb, table);
      encode(ProbeRecord{{1.0 * k, 2, 3}, {4, 5, -1.0 * k}}, rb, table);
    }
    const std::size_t pair = state_record_bytes(rb) + probe_record_bytes(rb);
    ASSERT_EQ(table.size(), 5 * pair);
    for (int k = 0; k < 5; ++k) {
      const std::uint8_t* at = table.data() + k * pair;
      const auto s = decode<StateRecord>(at, 0, rb);
      const auto p = decode<ProbeRecord>(at + state_record_bytes(rb), 0, rb);
      for (int c = 0; c < 3; ++c) {
        EXPECT_EQ(s.x[c], 0.25 * k + c);
        EXPECT_EQ(s.v[c], -0.5 * k - c);
      }
      EXPECT_EQ(p.x[0], 1.0 * k);
      EXPECT_EQ(p.force[2], -1.0 * k);
    }
    Bytes drives, materials;
    for (int j = 0; j < 3; ++j) {
      encode(DriveRecord{-0.001 * j, 0.5}, rb, drives);
      encode(MaterialTableRecord{100.0 + j, 2, 8, 0.1}, rb, materials);
    }
    EXPECT_EQ(decode<DriveRecord>(drives.data(), 2, rb).displacement_m,
              rb == 8 ? -0.002 : static_cast<double>(static_cast<float>(-0.002)));
    EXPECT_EQ(decode<MaterialTableRecord>(materials.data(), 2, rb).k1, 102.0);
  }
}

}  // namespace
}  // namespace rheosim::device
