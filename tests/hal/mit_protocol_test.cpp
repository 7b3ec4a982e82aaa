// MIT drive codec. Expected bytes are worked out by hand from the formula in hal/PROTOCOLS.md,
// x_int = round((x - min)·(2^bits - 1)/(max - min)), with the default MitRanges:
// p ±12.5 rad, v ±8 rad/s, kp 0..500, kd 0..5, τ ±144 N·m.
#include "stride/hal/mit_protocol.hpp"

#include <gtest/gtest.h>

#include <array>
#include <cmath>
#include <limits>
#include <random>

#include "alloc_counter.hpp"

namespace stride::hal {
namespace {

using Bytes = std::array<std::uint8_t, 8>;

Bytes bytes_of(const CanFrame& f) {
  Bytes b{};
  for (std::size_t i = 0; i < 8; ++i) b[i] = f.data[i];
  return b;
}

CanFrame frame_of(std::uint32_t id, std::initializer_list<std::uint8_t> data) {
  CanFrame f;
  f.id = id;
  f.len = static_cast<std::uint8_t>(data.size());
  std::size_t i = 0;
  for (std::uint8_t b : data) f.data[i++] = b;
  return f;
}

// Half a quantisation step of a field: the worst round-trip error with round-to-nearest.
double half_step(double lo, double hi, unsigned bits) {
  return 0.5 * (hi - lo) / static_cast<double>((1u << bits) - 1) + 1e-12;
}

TEST(MitCommand, WorkedExampleByHand) {
  // p = 1.0:   (1 + 12.5)·65535/25 = 35389.35 -> 35389 = 0x8A3D -> B0 = 0x8A, B1 = 0x3D
  // v = -2.0:  (-2 + 8)·4095/16    = 1535.625 -> 1536  = 0x600  -> B2 = 0x60, B3 high = 0x0
  // kp = 50:   50·4095/500         = 409.5    -> 410   = 0x19A  (a tie: rounds up)
  //                                               -> B3 low = 0x1, B4 = 0x9A
  // kd = 1.2:  1.2·4095/5          = 982.8    -> 983   = 0x3D7  -> B5 = 0x3D, B6 high = 0x7
  // τ = 3.0:   (3 + 144)·4095/288  = 2090.156 -> 2090  = 0x82A  -> B6 low = 0x8, B7 = 0x2A
  CanFrame f;
  const MitCommand cmd{.p_rad = 1.0, .v_radps = -2.0, .kp = 50.0, .kd = 1.2, .tau_ff_Nm = 3.0};
  ASSERT_EQ(mit_encode_command(0x01, cmd, MitRanges{}, f), MitEncodeStatus::kOk);
  EXPECT_EQ(f.id, 0x01u);
  EXPECT_EQ(f.len, 8);
  EXPECT_FALSE(f.extended);
  EXPECT_FALSE(f.remote);
  EXPECT_FALSE(f.fd);
  EXPECT_EQ(bytes_of(f), (Bytes{0x8A, 0x3D, 0x60, 0x01, 0x9A, 0x3D, 0x78, 0x2A}));
}

TEST(MitCommand, ZeroSetpointByHand) {
  // p = 0:  12.5·65535/25 = 32767.5 -> 32768 = 0x8000 (tie rounds up)
  // v = 0:  8·4095/16     = 2047.5  -> 2048  = 0x800
  // kp = kd = 0 -> 0x000;  τ = 0: 144·4095/288 = 2047.5 -> 2048 = 0x800
  // B0..B7 = 80 00 | 80 0·0 00 | 00 0·8 00
  CanFrame f;
  ASSERT_EQ(mit_encode_command(7, MitCommand{}, MitRanges{}, f), MitEncodeStatus::kOk);
  EXPECT_EQ(bytes_of(f), (Bytes{0x80, 0x00, 0x80, 0x00, 0x00, 0x00, 0x08, 0x00}));
}

TEST(MitCommand, ClampsEachFieldAndSaysSo) {
  // p = 20 > 12.5 -> 0xFFFF; v = -10 < -8 -> 0x000; kp = 600 > 500 -> 0xFFF;
  // kd = -1 < 0 -> 0x000; τ = -200 < -144 -> 0x000.
  // B0..B7 = FF FF | 00 0·F FF | 00 0·0 00
  CanFrame f;
  const MitCommand cmd{.p_rad = 20.0, .v_radps = -10.0, .kp = 600.0, .kd = -1.0, .tau_ff_Nm = -200};
  ASSERT_EQ(mit_encode_command(2, cmd, MitRanges{}, f), MitEncodeStatus::kClamped);
  EXPECT_EQ(bytes_of(f), (Bytes{0xFF, 0xFF, 0x00, 0x0F, 0xFF, 0x00, 0x00, 0x00}));

  // Exactly at the limits is not clamping.
  const MitCommand edge{.p_rad = 12.5, .v_radps = -8.0, .kp = 500.0, .kd = 0.0, .tau_ff_Nm = -144};
  EXPECT_EQ(mit_encode_command(2, edge, MitRanges{}, f), MitEncodeStatus::kOk);
  EXPECT_EQ(bytes_of(f), (Bytes{0xFF, 0xFF, 0x00, 0x0F, 0xFF, 0x00, 0x00, 0x00}));
}

TEST(MitCommand, OneFieldClampedIsReported) {
  CanFrame f;
  MitCommand cmd;
  cmd.kd = 5.0001;
  EXPECT_EQ(mit_encode_command(1, cmd, MitRanges{}, f), MitEncodeStatus::kClamped);
  cmd.kd = 5.0;
  EXPECT_EQ(mit_encode_command(1, cmd, MitRanges{}, f), MitEncodeStatus::kOk);
}

TEST(MitCommand, NonFiniteRefusedFrameUntouched) {
  const double bad[] = {std::numeric_limits<double>::quiet_NaN(),
                        std::numeric_limits<double>::infinity(),
                        -std::numeric_limits<double>::infinity()};
  for (int field = 0; field < 5; ++field) {
    for (double x : bad) {
      MitCommand cmd{.p_rad = 0.1, .v_radps = 0.2, .kp = 10, .kd = 1, .tau_ff_Nm = 2};
      double* fields[] = {&cmd.p_rad, &cmd.v_radps, &cmd.kp, &cmd.kd, &cmd.tau_ff_Nm};
      *fields[field] = x;
      CanFrame f = frame_of(0x55, {1, 2, 3});
      const CanFrame before = f;
      EXPECT_EQ(mit_encode_command(9, cmd, MitRanges{}, f), MitEncodeStatus::kNonFinite)
          << "field " << field << " value " << x;
      EXPECT_EQ(f.id, before.id);
      EXPECT_EQ(f.len, before.len);
      EXPECT_EQ(f.data, before.data);
    }
  }
}

TEST(MitCommand, BadRangesRefusedFrameUntouched) {
  MitRanges flat;
  flat.kd_min = flat.kd_max = 5.0;
  MitRanges inverted;
  inverted.p_min_rad = 1.0;
  inverted.p_max_rad = -1.0;
  MitRanges nan_range;
  nan_range.tau_max_Nm = std::numeric_limits<double>::quiet_NaN();
  for (const MitRanges& r : {flat, inverted, nan_range}) {
    CanFrame f = frame_of(0x55, {9});
    EXPECT_EQ(mit_encode_command(1, MitCommand{}, r, f), MitEncodeStatus::kBadRanges);
    EXPECT_EQ(f.id, 0x55u);
    EXPECT_EQ(f.len, 1);
    EXPECT_FALSE(mit_decode_reply(frame_of(0, {1, 2, 3, 4, 5, 6}), r).has_value());
  }
}

TEST(MitCommand, RoundTripWithinHalfAStep) {
  const MitRanges r;
  std::mt19937 rng(42);
  std::uniform_real_distribution<double> u(0.0, 1.0);
  auto in = [&](double lo, double hi) { return lo + (hi - lo) * u(rng); };
  for (int i = 0; i < 10000; ++i) {
    const MitCommand c{.p_rad = in(r.p_min_rad, r.p_max_rad),
                       .v_radps = in(r.v_min_radps, r.v_max_radps),
                       .kp = in(r.kp_min, r.kp_max),
                       .kd = in(r.kd_min, r.kd_max),
                       .tau_ff_Nm = in(r.tau_min_Nm, r.tau_max_Nm)};
    CanFrame f;
    const MitEncodeStatus st = mit_encode_command(3, c, r, f);
    ASSERT_TRUE(st == MitEncodeStatus::kOk || st == MitEncodeStatus::kClamped);
    const auto d = mit_decode_command(f, r);
    ASSERT_TRUE(d.has_value());
    EXPECT_NEAR(d->p_rad, c.p_rad, half_step(r.p_min_rad, r.p_max_rad, 16));
    EXPECT_NEAR(d->v_radps, c.v_radps, half_step(r.v_min_radps, r.v_max_radps, 12));
    EXPECT_NEAR(d->kp, c.kp, half_step(r.kp_min, r.kp_max, 12));
    EXPECT_NEAR(d->kd, c.kd, half_step(r.kd_min, r.kd_max, 12));
    // The special-frame guard may move τ by up to 3 codes, only at the very top of every range.
    EXPECT_NEAR(d->tau_ff_Nm, c.tau_ff_Nm, half_step(r.tau_min_Nm, r.tau_max_Nm, 12));
  }
}

TEST(MitCommand, NeverPacksIntoASpecialFrame) {
  // Everything at its maximum gives FF FF FF FF FF FF F·τ: τ = 143.9 would give
  // (143.9 + 144)·4095/288 = 4093.58 -> 4094 = 0xFFE -> B7 = FE, i.e. "set zero". The encoder
  // lowers τ's code to 0xFFB instead.
  const MitRanges r;
  for (double tau : {143.8, 143.9, 143.95}) {
    CanFrame f;
    const MitCommand c{.p_rad = 12.5, .v_radps = 8.0, .kp = 500, .kd = 5, .tau_ff_Nm = tau};
    ASSERT_EQ(mit_encode_command(1, c, r, f), MitEncodeStatus::kClamped) << tau;
    EXPECT_EQ(bytes_of(f), (Bytes{0xFF, 0xFF, 0xFF, 0xFF, 0xFF, 0xFF, 0xFF, 0xFB}));
    EXPECT_EQ(mit_classify_special(f), MitSpecial::kNone);
  }
  // τ at its maximum (0xFFF) is FF×8, which is not special and is left alone.
  CanFrame f;
  const MitCommand top{.p_rad = 12.5, .v_radps = 8.0, .kp = 500, .kd = 5, .tau_ff_Nm = 144};
  ASSERT_EQ(mit_encode_command(1, top, r, f), MitEncodeStatus::kOk);
  EXPECT_EQ(bytes_of(f), (Bytes{0xFF, 0xFF, 0xFF, 0xFF, 0xFF, 0xFF, 0xFF, 0xFF}));
  EXPECT_EQ(mit_classify_special(f), MitSpecial::kNone);
  EXPECT_TRUE(mit_decode_command(f, r).has_value());
}

TEST(MitSpecial, FramesAndClassification) {
  struct Case {
    MitSpecial which;
    std::uint8_t last;
  };
  for (const Case& c : {Case{MitSpecial::kEnterMotorMode, 0xFC},
                        Case{MitSpecial::kExitMotorMode, 0xFD}, Case{MitSpecial::kSetZero, 0xFE}}) {
    const CanFrame f = mit_special_frame(0x0C, c.which);
    EXPECT_EQ(f.id, 0x0Cu);
    EXPECT_EQ(f.len, 8);
    EXPECT_EQ(bytes_of(f), (Bytes{0xFF, 0xFF, 0xFF, 0xFF, 0xFF, 0xFF, 0xFF, c.last}));
    EXPECT_EQ(mit_classify_special(f), c.which);
    // A drive never takes a special frame for a setpoint.
    EXPECT_FALSE(mit_decode_command(f, MitRanges{}).has_value());

    CanFrame short_frame = f;
    short_frame.len = 7;
    EXPECT_EQ(mit_classify_special(short_frame), MitSpecial::kNone);
    CanFrame ext = f;
    ext.extended = true;
    EXPECT_EQ(mit_classify_special(ext), MitSpecial::kNone);
    CanFrame rtr = f;
    rtr.remote = true;
    EXPECT_EQ(mit_classify_special(rtr), MitSpecial::kNone);
    CanFrame one_off = f;
    one_off.data[3] = 0xFE;
    EXPECT_EQ(mit_classify_special(one_off), MitSpecial::kNone);
  }
  EXPECT_EQ(mit_classify_special(frame_of(1, {0xFF, 0xFF, 0xFF, 0xFF, 0xFF, 0xFF, 0xFF, 0xFB})),
            MitSpecial::kNone);
}

TEST(MitReply, WorkedExampleByHand) {
  // Drive 3 replies 03 8A 3D 7F F9 00 41 00 (8 bytes):
  // p = 0x8A3D = 35389 -> 35389·25/65535 - 12.5 = 1.0000381 rad
  // v = 0x7FF  = 2047  -> 2047·16/4095 - 8     = -0.0019536 rad/s
  // τ = 0x900  = 2304  -> 2304·288/4095 - 144  = 18.03956 N·m
  // B6 = 0x41 = 65 -> 65 - 40 = 25 °C;  B7 = 0x00: no error
  const CanFrame f = frame_of(0x000, {0x03, 0x8A, 0x3D, 0x7F, 0xF9, 0x00, 0x41, 0x00});
  const auto r = mit_decode_reply(f, MitRanges{});
  ASSERT_TRUE(r.has_value());
  EXPECT_EQ(r->drive_id, 3);
  EXPECT_NEAR(r->p_rad, 1.0000381, 1e-7);
  EXPECT_NEAR(r->v_radps, -0.0019536, 1e-7);
  EXPECT_NEAR(r->tau_Nm, 18.03956, 1e-5);
  EXPECT_TRUE(r->has_temperature);
  EXPECT_EQ(r->temperature_raw, 0x41);
  EXPECT_DOUBLE_EQ(mit_temperature_C(r->temperature_raw), 25.0);
  EXPECT_TRUE(r->has_error);
  EXPECT_EQ(r->error_code, 0);
}

TEST(MitReply, LengthsSixToEightOnly) {
  const std::initializer_list<std::uint8_t> nine = {1, 0x80, 0, 0x80, 0x08, 0, 0x41, 0x07, 0x99};
  CanFrame f9 = frame_of(0, nine);  // impossible on classic CAN, but the codec must not trust len
  EXPECT_FALSE(mit_decode_reply(f9, MitRanges{}).has_value());
  EXPECT_FALSE(mit_decode_reply(frame_of(0, {1, 0x80, 0, 0x80, 0x08}), MitRanges{}).has_value());
  EXPECT_FALSE(mit_decode_reply(frame_of(0, {}), MitRanges{}).has_value());

  const auto r6 = mit_decode_reply(frame_of(0, {1, 0x80, 0, 0x80, 0x08, 0}), MitRanges{});
  ASSERT_TRUE(r6.has_value());
  EXPECT_FALSE(r6->has_temperature);
  EXPECT_FALSE(r6->has_error);
  // p = 0x8000 -> 32768·25/65535 - 12.5 = 1.9e-4; v = 0x800 -> 2048·16/4095 - 8 = 1.95e-3;
  // τ = 0x800 -> 2048·288/4095 - 144 = 0.0352
  EXPECT_NEAR(r6->p_rad, 1.9074e-4, 1e-8);
  EXPECT_NEAR(r6->v_radps, 1.9536e-3, 1e-7);
  EXPECT_NEAR(r6->tau_Nm, 0.035165, 1e-6);

  const auto r7 = mit_decode_reply(frame_of(0, {1, 0x80, 0, 0x80, 0x08, 0, 0x55}), MitRanges{});
  ASSERT_TRUE(r7.has_value());
  EXPECT_TRUE(r7->has_temperature);
  EXPECT_EQ(r7->temperature_raw, 0x55);
  EXPECT_FALSE(r7->has_error);

  const auto r8 =
      mit_decode_reply(frame_of(0, {1, 0x80, 0, 0x80, 0x08, 0, 0x55, 0x07}), MitRanges{});
  ASSERT_TRUE(r8.has_value());
  EXPECT_EQ(r8->temperature_raw, 0x55);
  EXPECT_TRUE(r8->has_error);
  EXPECT_EQ(r8->error_code, 0x07);
}

TEST(MitReply, RemoteExtendedAndFdRejected) {
  CanFrame f = frame_of(0, {1, 0x80, 0, 0x80, 0x08, 0, 0x41, 0});
  ASSERT_TRUE(mit_decode_reply(f, MitRanges{}).has_value());
  CanFrame g = f;
  g.remote = true;
  EXPECT_FALSE(mit_decode_reply(g, MitRanges{}).has_value());
  EXPECT_FALSE(mit_reply_drive_id(g).has_value());
  g = f;
  g.extended = true;
  EXPECT_FALSE(mit_decode_reply(g, MitRanges{}).has_value());
  g = f;
  g.fd = true;
  EXPECT_FALSE(mit_decode_reply(g, MitRanges{}).has_value());
}

TEST(MitReply, DemultiplexOnByteZero) {
  // All drives answer on the same CAN id: only B0 tells them apart.
  for (std::uint8_t id = 1; id <= 12; ++id) {
    const CanFrame f = frame_of(0x000, {id, 0x80, 0x00, 0x80, 0x08, 0x00, 0x41, 0x00});
    ASSERT_EQ(mit_reply_drive_id(f), id);
    const auto r = mit_decode_reply(f, MitRanges{});
    ASSERT_TRUE(r.has_value());
    EXPECT_EQ(r->drive_id, id);
  }
  // A malformed (5-byte) reply still names its drive, so the HAL can charge the rejection to it.
  EXPECT_EQ(mit_reply_drive_id(frame_of(0, {0x2A, 1, 2, 3, 4})), 0x2A);
  EXPECT_FALSE(mit_reply_drive_id(frame_of(0, {})).has_value());
}

TEST(MitReply, EncodeRoundTripKeepsTemperatureAndError) {
  const MitRanges r;
  MitReply in{.drive_id = 11, .p_rad = -3.21, .v_radps = 4.5, .tau_Nm = -77.7};
  CanFrame f = mit_encode_reply(0x000, in, r);
  EXPECT_EQ(f.len, 6);
  in.has_temperature = true;
  in.temperature_raw = mit_temperature_raw(61.0);  // 101 = 0x65
  f = mit_encode_reply(0x000, in, r);
  EXPECT_EQ(f.len, 7);
  EXPECT_EQ(f.data[6], 0x65);
  in.has_error = true;
  in.error_code = 0x03;
  f = mit_encode_reply(0x000, in, r);
  EXPECT_EQ(f.len, 8);
  EXPECT_EQ(f.id, 0x000u);
  const auto out = mit_decode_reply(f, r);
  ASSERT_TRUE(out.has_value());
  EXPECT_EQ(out->drive_id, 11);
  EXPECT_NEAR(out->p_rad, in.p_rad, half_step(r.p_min_rad, r.p_max_rad, 16));
  EXPECT_NEAR(out->v_radps, in.v_radps, half_step(r.v_min_radps, r.v_max_radps, 12));
  EXPECT_NEAR(out->tau_Nm, in.tau_Nm, half_step(r.tau_min_Nm, r.tau_max_Nm, 12));
  EXPECT_EQ(out->temperature_raw, 0x65);
  EXPECT_DOUBLE_EQ(mit_temperature_C(out->temperature_raw), 61.0);
  EXPECT_EQ(out->error_code, 0x03);

  // Error without temperature still sends B6 (as 0) so that B7 has a place.
  MitReply err_only{.drive_id = 1, .has_error = true, .error_code = 9};
  f = mit_encode_reply(0, err_only, r);
  EXPECT_EQ(f.len, 8);
  EXPECT_EQ(f.data[6], 0);
  EXPECT_EQ(f.data[7], 9);
}

TEST(MitReply, DriveSideSaturatesAndMapsNanToMinimum) {
  const MitRanges r;
  const MitReply wild{.drive_id = 1,
                      .p_rad = 100.0,
                      .v_radps = std::numeric_limits<double>::quiet_NaN(),
                      .tau_Nm = -1e9};
  const auto out = mit_decode_reply(mit_encode_reply(0, wild, r), r);
  ASSERT_TRUE(out.has_value());
  EXPECT_DOUBLE_EQ(out->p_rad, r.p_max_rad);
  EXPECT_DOUBLE_EQ(out->v_radps, r.v_min_radps);
  EXPECT_DOUBLE_EQ(out->tau_Nm, r.tau_min_Nm);
}

TEST(MitReply, CustomRangesRoundTrip) {
  // An AK80-9-like drive: v ±50 rad/s, τ ±18 N·m.
  MitRanges r;
  r.v_min_radps = -50;
  r.v_max_radps = 50;
  r.tau_min_Nm = -18;
  r.tau_max_Nm = 18;
  const MitReply in{.drive_id = 5, .p_rad = 0.5, .v_radps = -12.25, .tau_Nm = 6.5};
  const auto out = mit_decode_reply(mit_encode_reply(0x7F, in, r), r);
  ASSERT_TRUE(out.has_value());
  EXPECT_NEAR(out->v_radps, in.v_radps, half_step(-50, 50, 12));
  EXPECT_NEAR(out->tau_Nm, in.tau_Nm, half_step(-18, 18, 12));
}

TEST(MitScaling, EndpointsAndTemperature) {
  EXPECT_EQ(mit_float_to_uint(-12.5, -12.5, 12.5, 16), 0u);
  EXPECT_EQ(mit_float_to_uint(12.5, -12.5, 12.5, 16), 0xFFFFu);
  EXPECT_EQ(mit_float_to_uint(std::numeric_limits<double>::quiet_NaN(), 0, 1, 12), 0u);
  EXPECT_DOUBLE_EQ(mit_uint_to_float(0, -8, 8, 12), -8.0);
  EXPECT_DOUBLE_EQ(mit_uint_to_float(0xFFF, -8, 8, 12), 8.0);
  EXPECT_DOUBLE_EQ(mit_temperature_C(0), -40.0);
  EXPECT_DOUBLE_EQ(mit_temperature_C(255), 215.0);
  EXPECT_EQ(mit_temperature_raw(25.0), 65);
  EXPECT_EQ(mit_temperature_raw(-60.0), 0);
  EXPECT_EQ(mit_temperature_raw(300.0), 255);
  EXPECT_EQ(mit_temperature_raw(std::numeric_limits<double>::quiet_NaN()), 0);
}

TEST(MitCodec, NoAllocation) {
  const MitRanges r;
  CanFrame f;
  std::size_t n = 0;
  {
    test::AllocationCount count;
    for (int i = 0; i < 100; ++i) {
      mit_encode_command(1, MitCommand{.p_rad = 0.01 * i}, r, f);
      (void)mit_decode_command(f, r);
      (void)mit_decode_reply(mit_encode_reply(0, MitReply{.drive_id = 1}, r), r);
      (void)mit_special_frame(1, MitSpecial::kEnterMotorMode);
    }
    n = count.count();
  }
  EXPECT_EQ(n, 0u);
}

}  // namespace
}  // namespace stride::hal
