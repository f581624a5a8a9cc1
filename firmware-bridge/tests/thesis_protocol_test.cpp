#include "firmware_bridge/thesis_protocol.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <limits>
#include <random>
#include <span>
#include <string>
#include <string_view>
#include <vector>

#include "firmware_bridge/board_frame.hpp"
#include "firmware_bridge/decoder_stats.hpp"
#include "firmware_bridge/electrical.hpp"

namespace firmware_bridge::thesis {
namespace {

using FsrReadings = std::array<std::uint16_t, kFsrCount>;
using PressureReadings = std::array<std::uint16_t, kPressureFields>;

constexpr float kInf = std::numeric_limits<float>::infinity();

// A spread of readings over the whole 10-bit range, different for every sensor and every
// `variant`, including the two ends (0 -> "00.00", 1023 -> "inf").
FsrReadings varied_fsr(unsigned variant) {
  FsrReadings adc{};
  for (std::size_t i = 0; i < kFsrCount; ++i) {
    adc[i] = static_cast<std::uint16_t>((i * 97 + variant * 131) % (kAdcFullScale + 1));
  }
  adc[variant % kFsrCount] = 0;
  adc[(variant + 5) % kFsrCount] = kAdcFullScale;
  adc[(variant + 9) % kFsrCount] = kAdcFullScale - 1;
  return adc;
}

PressureReadings varied_pressure(unsigned variant) {
  return {static_cast<std::uint16_t>((300 + variant * 7) % 1024),
          static_cast<std::uint16_t>((512 + variant * 11) % 1024),
          static_cast<std::uint16_t>((variant * 13) % 1024)};
}

std::string good_line(unsigned variant) {
  const FsrReadings fsr = varied_fsr(variant);
  const PressureReadings pressure = varied_pressure(variant);
  return encode_frame(fsr, pressure);
}

// The sketch's arithmetic in double precision: map() to whole millivolts, then G = 1e6 / R.
double sketch_conductance_us(std::uint16_t adc) {
  const long millivolts = static_cast<long>(adc) * 5000 / 1023;
  if (millivolts == 0) return 0.0;
  if (millivolts == 5000) return std::numeric_limits<double>::infinity();
  const double resistance =
      (5000.0 - static_cast<double>(millivolts)) * 10000.0 / static_cast<double>(millivolts);
  return 1e6 / resistance;
}

// Printing with two decimals (rounding by adding 0.005 in float) and parsing back as float:
// half a hundredth of rounding, plus float steps of the value in the sketch and in the decoder.
double print_tolerance(double conductance_us) {
  return 0.005 + 4.0 * conductance_us * std::numeric_limits<float>::epsilon();
}

// Field k of a line, without its ';'.
std::string_view field_of(std::string_view line, std::size_t k) {
  std::size_t start = 0;
  for (std::size_t i = 0; i < k; ++i) start = line.find(';', start) + 1;
  return line.substr(start, line.find(';', start) - start);
}

// `line` with field k (0-based) replaced by `text`.
std::string with_field(const std::string& line, std::size_t k, std::string_view text) {
  std::size_t start = 0;
  for (std::size_t i = 0; i < k; ++i) start = line.find(';', start) + 1;
  const std::size_t stop = line.find(';', start);
  std::string out = line;
  out.replace(start, stop - start, text);
  return out;
}

std::span<const std::uint8_t> as_bytes(std::string_view text) {
  return {reinterpret_cast<const std::uint8_t*>(text.data()), text.size()};
}

struct Collected {
  std::vector<BoardFrame> frames;
  FrameCallback callback() {
    return [this](const BoardFrame& frame) { frames.push_back(frame); };
  }
};

// Feeds `stream` in pieces of the given sizes (cycling through them).
Collected feed_in_chunks(ThesisDecoder& decoder, std::string_view stream,
                         const std::vector<std::size_t>& sizes) {
  Collected out;
  const FrameCallback callback = out.callback();
  std::size_t offset = 0;
  for (std::size_t i = 0; offset < stream.size(); ++i) {
    const std::size_t size = std::min(sizes[i % sizes.size()], stream.size() - offset);
    decoder.feed(as_bytes(stream.substr(offset, size)), callback);
    offset += size;
  }
  return out;
}

Collected feed_whole(ThesisDecoder& decoder, std::string_view stream) {
  return feed_in_chunks(decoder, stream, {stream.size()});
}

Collected feed_byte_at_a_time(ThesisDecoder& decoder, std::string_view stream) {
  return feed_in_chunks(decoder, stream, {1});
}

void expect_same_frame(const BoardFrame& actual, const BoardFrame& expected) {
  EXPECT_EQ(actual.seq, expected.seq);
  EXPECT_EQ(actual.conductance_us, expected.conductance_us);
  EXPECT_EQ(actual.pressure_adc, expected.pressure_adc);
  EXPECT_EQ(actual.pneumatic_channels, expected.pneumatic_channels);
}

void expect_same_stats(const DecoderStats& actual, const DecoderStats& expected) {
  EXPECT_EQ(actual.bytes, expected.bytes);
  EXPECT_EQ(actual.frames, expected.frames);
  EXPECT_EQ(actual.dropped, expected.dropped);
}

// The readings of `line` (built by good_line(variant)) arrived intact in `frame`.
void expect_frame_of_variant(const BoardFrame& frame, unsigned variant) {
  const FsrReadings fsr = varied_fsr(variant);
  const PressureReadings pressure = varied_pressure(variant);
  for (std::size_t i = 0; i < kFsrCount; ++i) {
    const double expected = sketch_conductance_us(fsr[i]);
    if (std::isinf(expected)) {
      EXPECT_EQ(frame.conductance_us[i], kInf) << "sensor ID " << i + 1;
    } else {
      EXPECT_NEAR(frame.conductance_us[i], expected, print_tolerance(expected))
          << "sensor ID " << i + 1;
    }
  }
  for (std::size_t i = 0; i < kPressureFields; ++i) {
    EXPECT_EQ(frame.pressure_adc[i], pressure[i]);
  }
}

// good_line(1) + `bad` + good_line(2): `bad` is dropped for exactly `reason`, and both good
// frames around it come through, whether the stream arrives whole or one byte at a time.
void expect_dropped_as(std::string_view bad, DropReason reason) {
  const std::string stream = good_line(1) + std::string(bad) + good_line(2);
  for (const bool byte_at_a_time : {false, true}) {
    SCOPED_TRACE(byte_at_a_time ? "one byte at a time" : "in one feed");
    ThesisDecoder decoder;
    const Collected out =
        byte_at_a_time ? feed_byte_at_a_time(decoder, stream) : feed_whole(decoder, stream);
    EXPECT_EQ(decoder.stats().dropped_by(reason), 1u) << to_string(reason);
    EXPECT_EQ(decoder.stats().dropped_total(), 1u);
    ASSERT_EQ(out.frames.size(), 2u);
    EXPECT_EQ(out.frames[1].seq, 2u);
    expect_frame_of_variant(out.frames[0], 1);
    expect_frame_of_variant(out.frames[1], 2);
  }
}

// ---- Arduino printing -----------------------------------------------------------------------

TEST(ArduinoPrintFloat, PrintsTwoDecimalsAfterAddingFiveThousandths) {
  EXPECT_EQ(arduino_print_float(0.0f), "0.00");
  EXPECT_EQ(arduino_print_float(-0.0f), "0.00");
  EXPECT_EQ(arduino_print_float(0.25f), "0.25");
  EXPECT_EQ(arduino_print_float(1.5f), "1.50");
  EXPECT_EQ(arduino_print_float(1.999f), "2.00");
  EXPECT_EQ(arduino_print_float(0.995f), "1.00");
  EXPECT_EQ(arduino_print_float(100.0f), "100.00");
  EXPECT_EQ(arduino_print_float(4294967040.0f), "4294967040.00");
}

TEST(ArduinoPrintFloat, PrintsASignBeforeTheMagnitudeOfANegativeNumber) {
  EXPECT_EQ(arduino_print_float(-1.5f), "-1.50");
  EXPECT_EQ(arduino_print_float(-0.001f), "-0.00");
}

TEST(ArduinoPrintFloat, PrintsNanInfAndOvfAsTheAvrCoreDoes) {
  EXPECT_EQ(arduino_print_float(std::numeric_limits<float>::quiet_NaN()), "nan");
  EXPECT_EQ(arduino_print_float(kInf), "inf");
  EXPECT_EQ(arduino_print_float(-kInf), "inf");
  EXPECT_EQ(arduino_print_float(4294967296.0f), "ovf");
  EXPECT_EQ(arduino_print_float(-4294967296.0f), "ovf");
  EXPECT_EQ(arduino_print_float(-4294967040.0f), "-4294967040.00");
}

TEST(SketchConductanceField, PrintsZeroVoltsAsTheSketchsLiteral) {
  EXPECT_EQ(sketch_conductance_field(0), "00.00");
}

TEST(SketchConductanceField, PrintsFullScaleAsInfBecauseTheSketchDividesByZero) {
  EXPECT_EQ(sketch_conductance_field(kAdcFullScale), "inf");
}

TEST(SketchConductanceField, PrintsTheLargestFiniteReadingBelowTheDecoderLimit) {
  EXPECT_EQ(sketch_conductance_field(kAdcFullScale - 1), "99900.00");
  EXPECT_EQ(sketch_conductance_field(1), "0.08");  // 4 mV: 12.49 MOhm
}

TEST(SketchConductanceField, ComputesWithTheSketchsWholeMillivoltsNotTheExactVoltage) {
  // map() truncates to whole millivolts, so near full scale the sketch's value is well below
  // the exact divider equation: this is why the decoder is compared with the sketch arithmetic.
  for (std::uint16_t adc = 1; adc < kAdcFullScale; ++adc) {
    const long millivolts = static_cast<long>(adc) * 5000 / 1023;
    const auto g = [](double mv) { return 100.0 * mv / (5000.0 - mv); };  // uS from mV
    const double exact = conductance_us_from_adc(adc);
    EXPECT_GE(exact, g(static_cast<double>(millivolts)) * (1 - 1e-12)) << adc;
    EXPECT_LT(exact, g(static_cast<double>(millivolts + 1))) << adc;
  }
}

// ---- Encoding -----------------------------------------------------------------------------

TEST(EncodeFrame, EndsEveryFieldWithASemicolonAndTheLineWithTheTagAndCrLf) {
  const std::string line = good_line(3);
  EXPECT_EQ(std::count(line.begin(), line.end(), ';'), static_cast<long>(kFieldCount));
  ASSERT_GE(line.size(), 4u);
  EXPECT_EQ(line.substr(line.size() - 5), ";LF\r\n");
  EXPECT_EQ(std::count(line.begin(), line.end(), '\n'), 1);
}

TEST(EncodeFrame, PrintsSensorReadingsInFieldOrderAndPressuresAsPlainIntegers) {
  FsrReadings fsr{};
  fsr[0] = kAdcFullScale;  // sensor ID 1 -> field 0
  fsr[71] = 1;             // sensor ID 72 -> field 71
  const PressureReadings pressure{0, 512, 1023};
  const std::string line = encode_frame(fsr, pressure);
  EXPECT_EQ(field_of(line, 0), "inf");
  EXPECT_EQ(field_of(line, 1), "00.00");
  EXPECT_EQ(field_of(line, 71), "0.08");
  EXPECT_EQ(field_of(line, 72), "0");
  EXPECT_EQ(field_of(line, 73), "512");
  EXPECT_EQ(field_of(line, 74), "1023");
}

TEST(EncodeFrame, MakesTheLongestLineExactlyTheDecoderLineLimit) {
  FsrReadings fsr{};
  fsr.fill(kAdcFullScale - 1);
  const PressureReadings pressure{1023, 1023, 1023};
  EXPECT_EQ(encode_frame(fsr, pressure).size(), kMaxLineBytes);
}

// ---- Decoding good lines --------------------------------------------------------------------

TEST(ThesisDecoder, DecodesAnEncodedLineBackToTheSketchsReadings) {
  ThesisDecoder decoder;
  const Collected out = feed_whole(decoder, good_line(4));
  ASSERT_EQ(out.frames.size(), 1u);
  const BoardFrame& frame = out.frames[0];
  EXPECT_EQ(frame.protocol, Protocol::kThesis);
  EXPECT_EQ(frame.seq, 1u);
  EXPECT_EQ(frame.pneumatic_channels, kPressureFields);
  EXPECT_FALSE(frame.board_time_ms.has_value());
  EXPECT_FALSE(frame.fsr_adc.has_value());
  EXPECT_FALSE(frame.supply_adc.has_value());
  EXPECT_FALSE(frame.status.has_value());
  expect_frame_of_variant(frame, 4);
  EXPECT_EQ(decoder.stats().frames, 1u);
  EXPECT_EQ(decoder.stats().dropped_total(), 0u);
}

TEST(ThesisDecoder, AgreesWithTheDividerEquationWithinPrintAndMillivoltResolution) {
  const FsrReadings fsr = varied_fsr(5);
  ThesisDecoder decoder;
  const Collected out = feed_whole(decoder, encode_frame(fsr, varied_pressure(5)));
  ASSERT_EQ(out.frames.size(), 1u);
  for (std::size_t i = 0; i < kFsrCount; ++i) {
    const double exact = conductance_us_from_adc(fsr[i]);
    const long millivolts = static_cast<long>(fsr[i]) * 5000 / 1023;
    // The exact value lies within one millivolt step above the sketch's; add print resolution.
    const double step = sketch_conductance_us(static_cast<std::uint16_t>(fsr[i] + 1)) -
                        sketch_conductance_us(fsr[i]);
    if (std::isinf(exact)) {
      EXPECT_EQ(out.frames[0].conductance_us[i], kInf);
    } else if (millivolts == 4995) {  // 1022 counts: the next millivolt step is full scale
      EXPECT_NEAR(out.frames[0].conductance_us[i], exact, 0.025 * exact);
    } else {
      EXPECT_NEAR(out.frames[0].conductance_us[i], exact, std::abs(step) + 0.01) << i;
    }
  }
}

TEST(ThesisDecoder, ParsesBackEveryReadingTheSketchCanPrint) {
  ThesisDecoder decoder;
  Collected out;
  const FrameCallback callback = out.callback();
  for (std::uint16_t adc = 0; adc <= kAdcFullScale; ++adc) {
    FsrReadings fsr{};
    fsr.fill(adc);
    const std::string line = encode_frame(fsr, PressureReadings{adc, adc, adc});
    decoder.feed(as_bytes(line), callback);
    ASSERT_EQ(out.frames.size(), adc + 1u) << "adc " << adc << ": " << line;
    const double expected = sketch_conductance_us(adc);
    for (const float g : out.frames.back().conductance_us) {
      if (std::isinf(expected)) {
        EXPECT_EQ(g, kInf);
      } else {
        EXPECT_NEAR(g, expected, print_tolerance(expected)) << "adc " << adc;
      }
    }
    EXPECT_EQ(out.frames.back().pressure_adc[2], adc);
  }
  EXPECT_EQ(decoder.stats().dropped_total(), 0u);
}

TEST(ThesisDecoder, AcceptsInfAsPositiveInfinity) {
  FsrReadings fsr{};
  fsr.fill(kAdcFullScale);
  ThesisDecoder decoder;
  const Collected out = feed_whole(decoder, encode_frame(fsr, PressureReadings{1, 2, 3}));
  ASSERT_EQ(out.frames.size(), 1u);
  for (const float g : out.frames[0].conductance_us) EXPECT_EQ(g, kInf);
}

TEST(ThesisDecoder, AcceptsTheLargestFiniteConductanceAndAnyNumberOfIntegerDigits) {
  const std::string line = with_field(with_field(good_line(1), 3, "100000.00"), 4, "0.07");
  ThesisDecoder decoder;
  const Collected out = feed_whole(decoder, line);
  ASSERT_EQ(out.frames.size(), 1u);
  EXPECT_EQ(out.frames[0].conductance_us[3], 100000.0f);
  EXPECT_EQ(out.frames[0].conductance_us[4], 0.07f);
}

TEST(ThesisDecoder, DecodesManyFramesFromOneFeedInOrder) {
  std::string stream;
  constexpr unsigned kFrames = 50;
  for (unsigned v = 0; v < kFrames; ++v) stream += good_line(v);
  ThesisDecoder decoder;
  const Collected out = feed_whole(decoder, stream);
  ASSERT_EQ(out.frames.size(), kFrames);
  for (unsigned v = 0; v < kFrames; ++v) {
    EXPECT_EQ(out.frames[v].seq, v + 1);
    expect_frame_of_variant(out.frames[v], v);
  }
  EXPECT_EQ(decoder.stats().frames, kFrames);
  EXPECT_EQ(decoder.stats().bytes, stream.size());
}

TEST(ThesisDecoder, DecodesAStreamFedOneByteAtATime) {
  const std::string stream = good_line(7) + good_line(8) + good_line(9);
  ThesisDecoder decoder;
  const Collected out = feed_byte_at_a_time(decoder, stream);
  ASSERT_EQ(out.frames.size(), 3u);
  expect_frame_of_variant(out.frames[0], 7);
  expect_frame_of_variant(out.frames[1], 8);
  expect_frame_of_variant(out.frames[2], 9);
  EXPECT_EQ(decoder.stats().bytes, stream.size());
}

TEST(ThesisDecoder, IgnoresAnEmptyFeedAndAMissingCallback) {
  ThesisDecoder decoder;
  decoder.feed({}, {});
  const std::string line = good_line(1);
  decoder.feed(as_bytes(line), {});
  EXPECT_EQ(decoder.stats().frames, 1u);
  EXPECT_EQ(decoder.stats().bytes, line.size());
}

// A stream with good lines, every kind of bad line, and an overlong run, so chunk boundaries
// land inside every state of the decoder.
std::string mixed_stream() {
  std::string stream = good_line(10).substr(200);  // joined mid-line
  stream += good_line(11);
  stream += "\r\n";
  stream += with_field(good_line(12), 30, "nan");
  stream += std::string(kMaxLineBytes + 40, '7') + "\r\n";
  stream += good_line(13);
  stream += "12.34;\r56.78;LF\r\n";
  stream += std::string("ab\0cd\r\n", 7);
  stream += good_line(14);
  stream += "\x01\xff\n";
  stream += good_line(15).substr(0, 300) + "\n";
  stream += good_line(16);
  return stream;
}

TEST(ThesisDecoder, GivesTheSameResultForEveryChunkSize) {
  const std::string stream = mixed_stream();
  ThesisDecoder reference_decoder;
  const Collected reference = feed_whole(reference_decoder, stream);
  ASSERT_EQ(reference.frames.size(), 4u);
  ASSERT_EQ(reference_decoder.stats().dropped_total(), 8u);
  for (std::size_t size = 1; size <= stream.size(); ++size) {
    SCOPED_TRACE(size);
    ThesisDecoder decoder;
    const Collected out = feed_in_chunks(decoder, stream, {size});
    ASSERT_EQ(out.frames.size(), reference.frames.size());
    for (std::size_t i = 0; i < out.frames.size(); ++i) {
      expect_same_frame(out.frames[i], reference.frames[i]);
    }
    expect_same_stats(decoder.stats(), reference_decoder.stats());
  }
}

TEST(ThesisDecoder, GivesTheSameResultForRandomChunkings) {
  const std::string stream = mixed_stream();
  ThesisDecoder reference_decoder;
  const Collected reference = feed_whole(reference_decoder, stream);
  std::mt19937 rng(20161011);  // fixed seed: the sketch's last edit date
  std::uniform_int_distribution<std::size_t> chunk(1, 700);
  for (int round = 0; round < 300; ++round) {
    std::vector<std::size_t> sizes(17);
    for (std::size_t& size : sizes) size = chunk(rng) % (round % 3 == 0 ? 8 : 700) + 1;
    ThesisDecoder decoder;
    const Collected out = feed_in_chunks(decoder, stream, sizes);
    ASSERT_EQ(out.frames.size(), reference.frames.size()) << "round " << round;
    for (std::size_t i = 0; i < out.frames.size(); ++i) {
      expect_same_frame(out.frames[i], reference.frames[i]);
    }
    expect_same_stats(decoder.stats(), reference_decoder.stats());
  }
}

// ---- Dropping bad lines, one reason each -----------------------------------------------------

TEST(ThesisDecoderDrops, ALineWithOneFieldTooFew) {
  const std::string line = good_line(20);
  expect_dropped_as(line.substr(line.find(';') + 1), DropReason::kTooFewFields);
}

TEST(ThesisDecoderDrops, ALineWithOnlyTheTagAsTooFewFields) {
  expect_dropped_as("LF\r\n", DropReason::kTooFewFields);
}

TEST(ThesisDecoderDrops, ALineWithOneFieldTooMany) {
  std::string line = good_line(21);
  line.insert(line.size() - 4, "12.34;");
  expect_dropped_as(line, DropReason::kTooManyFields);
}

TEST(ThesisDecoderDrops, APartLineRunIntoTheNextAsTooManyFields) {
  // The board reset mid-line: 20 fields of one line, then a whole line (all "00.00;", so the
  // two together stay within the line limit).
  const FsrReadings fsr{};
  const std::string line = encode_frame(fsr, PressureReadings{1, 2, 3});
  ASSERT_LT(20 * 6 + line.size(), kMaxLineBytes);
  expect_dropped_as(line.substr(0, 20 * 6) + line, DropReason::kTooManyFields);
}

TEST(ThesisDecoderDrops, ANonNumericConductanceAsABadNumber) {
  expect_dropped_as(with_field(good_line(23), 10, "ab.cd"), DropReason::kBadNumber);
}

TEST(ThesisDecoderDrops, AConductanceWithoutTwoDecimalsAsABadNumber) {
  expect_dropped_as(with_field(good_line(24), 0, "12.3"), DropReason::kBadNumber);
  expect_dropped_as(with_field(good_line(24), 1, "12"), DropReason::kBadNumber);
  expect_dropped_as(with_field(good_line(24), 2, ".25"), DropReason::kBadNumber);
  expect_dropped_as(with_field(good_line(24), 3, "1.234"), DropReason::kBadNumber);
  expect_dropped_as(with_field(good_line(24), 4, "1 .23"), DropReason::kBadNumber);
}

TEST(ThesisDecoderDrops, AnEmptyFieldAsABadNumber) {
  expect_dropped_as(with_field(good_line(25), 40, ""), DropReason::kBadNumber);
  expect_dropped_as(with_field(good_line(25), 73, ""), DropReason::kBadNumber);
}

TEST(ThesisDecoderDrops, ANonNumericPressureAsABadNumber) {
  expect_dropped_as(with_field(good_line(26), 72, "1a"), DropReason::kBadNumber);
  expect_dropped_as(with_field(good_line(26), 74, "5.00"), DropReason::kBadNumber);
  expect_dropped_as(with_field(good_line(26), 73, "inf"), DropReason::kBadNumber);
}

TEST(ThesisDecoderDrops, NanAsASpecialValue) {
  expect_dropped_as(with_field(good_line(27), 5, "nan"), DropReason::kSpecialValue);
}

TEST(ThesisDecoderDrops, OvfAsASpecialValue) {
  expect_dropped_as(with_field(good_line(28), 71, "ovf"), DropReason::kSpecialValue);
}

TEST(ThesisDecoderDrops, ANegativeConductanceAsASpecialValue) {
  expect_dropped_as(with_field(good_line(29), 12, "-12.34"), DropReason::kSpecialValue);
}

TEST(ThesisDecoderDrops, AConductanceAboveTheFiniteLimitAsOutOfRange) {
  expect_dropped_as(with_field(good_line(30), 6, "100000.01"), DropReason::kOutOfRange);
  expect_dropped_as(with_field(good_line(30), 7, "99999999999999999999.00"),
                    DropReason::kOutOfRange);
}

TEST(ThesisDecoderDrops, APressureAboveTenBitsAsOutOfRange) {
  expect_dropped_as(with_field(good_line(31), 72, "1024"), DropReason::kOutOfRange);
  expect_dropped_as(with_field(good_line(31), 74, "00001"), DropReason::kOutOfRange);
}

TEST(ThesisDecoderDrops, OnlyTheFirstBadFieldOfALine) {
  const std::string line =
      with_field(with_field(with_field(good_line(32), 3, "nan"), 9, "x"), 72, "2000");
  expect_dropped_as(line, DropReason::kSpecialValue);
}

TEST(ThesisDecoderDrops, ALineWithoutItsTag) {
  std::string line = good_line(33);
  expect_dropped_as(line.substr(0, line.size() - 4) + "\r\n", DropReason::kMissingTag);
  expect_dropped_as(line.substr(0, line.size() - 4) + "LX\r\n", DropReason::kMissingTag);
  expect_dropped_as(line.substr(0, line.size() - 4) + "LFLF\r\n", DropReason::kMissingTag);
}

TEST(ThesisDecoderDrops, ALineEndedByABareLf) {
  const std::string line = good_line(34);
  expect_dropped_as(line.substr(0, line.size() - 2) + "\n", DropReason::kBadLineEnd);
}

TEST(ThesisDecoderDrops, ALineWithABareCrInside) {
  std::string line = good_line(35);
  line.insert(50, "\r");
  expect_dropped_as(line, DropReason::kBadLineEnd);
  expect_dropped_as(line.substr(0, line.size() - 2) + "\r\r\n", DropReason::kBadLineEnd);
}

TEST(ThesisDecoderDrops, ALineWithANulByte) {
  std::string line = good_line(36);
  line[20] = '\0';
  expect_dropped_as(line, DropReason::kNulByte);
}

TEST(ThesisDecoderDrops, ALineWithBinaryNoise) {
  for (const char noise : {'\x01', '\t', '\x7f', '\x80', '\xff'}) {
    std::string line = good_line(37);
    line[100] = noise;
    expect_dropped_as(line, DropReason::kBinaryNoise);
  }
}

TEST(ThesisDecoderDrops, ByteFaultsBeforeLineFaultsAndInTheOrderTheyAppear) {
  std::string line = good_line(38);
  line[30] = '\xfe';
  line[60] = '\0';
  expect_dropped_as(line, DropReason::kBinaryNoise);
  line[10] = '\0';
  expect_dropped_as(line, DropReason::kNulByte);
  line.insert(5, "\r");
  expect_dropped_as(line, DropReason::kBadLineEnd);
  expect_dropped_as(std::string("x\0;LF\n", 6), DropReason::kNulByte);
}

TEST(ThesisDecoderDrops, AnEmptyLine) {
  expect_dropped_as("\r\n", DropReason::kEmptyLine);
  expect_dropped_as("\n", DropReason::kEmptyLine);
}

TEST(ThesisDecoderDrops, AnOverlongLineOnceAndSkipsToItsEnd) {
  expect_dropped_as(std::string(kMaxLineBytes + 1, '1') + "\r\n", DropReason::kOverlong);
  expect_dropped_as(std::string(5 * kMaxLineBytes, '1') + "\r\n", DropReason::kOverlong);
  std::string noisy_tail(3 * kMaxLineBytes, '2');
  noisy_tail[2 * kMaxLineBytes] = '\0';  // after the limit: part of the discarded run
  expect_dropped_as(noisy_tail + "\n", DropReason::kOverlong);
}

TEST(ThesisDecoderDrops, ALineOfExactlyTheLimitAsWhatIsWrongWithItNotAsOverlong) {
  expect_dropped_as(std::string(kMaxLineBytes - 1, '1') + "\r\n", DropReason::kTooFewFields);
  expect_dropped_as(std::string(kMaxLineBytes, '1') + "\n", DropReason::kBadLineEnd);
}

TEST(ThesisDecoderDrops, AnOverlongLineWithAByteFaultAsThatFault) {
  std::string line(2 * kMaxLineBytes, '1');
  line[kMaxLineBytes - 3] = '\x90';
  expect_dropped_as(line + "\r\n", DropReason::kBinaryNoise);
}

TEST(ThesisDecoderDrops, AnOverlongRunStillBeingReceivedOnlyOnce) {
  ThesisDecoder decoder;
  const std::string run(kMaxLineBytes * 3, '5');
  for (int i = 0; i < 4; ++i) feed_whole(decoder, run);
  EXPECT_EQ(decoder.stats().dropped_by(DropReason::kOverlong), 1u);
  const Collected out = feed_whole(decoder, "\r\n" + good_line(39));
  ASSERT_EQ(out.frames.size(), 1u);
  expect_frame_of_variant(out.frames[0], 39);
  EXPECT_EQ(decoder.stats().dropped_total(), 1u);
}

TEST(ThesisDecoderDrops, ATruncatedFirstLineWhereverTheHostJoinedTheStream) {
  const std::string first = good_line(40);
  const std::string next = good_line(41);
  // Joining inside the first field's integer digits leaves a well-formed line (see below).
  const std::size_t first_detectable_cut = first.find('.');
  ASSERT_LT(first_detectable_cut, 6u);
  for (std::size_t cut = first_detectable_cut; cut < first.size(); ++cut) {
    SCOPED_TRACE(cut);
    ThesisDecoder decoder;
    const Collected out = feed_whole(decoder, first.substr(cut) + next);
    // Inside the first field the count is still right but the field is cut: ".49;", ";".
    const DropReason expected = cut >= first.size() - 2  ? DropReason::kEmptyLine
                                : cut <= first.find(';') ? DropReason::kBadNumber
                                                         : DropReason::kTooFewFields;
    EXPECT_EQ(decoder.stats().dropped_by(expected), 1u);
    EXPECT_EQ(decoder.stats().dropped_total(), 1u);
    ASSERT_EQ(out.frames.size(), 1u);
    EXPECT_EQ(out.frames[0].seq, 1u);
    expect_frame_of_variant(out.frames[0], 41);
  }
}

TEST(ThesisDecoder, CannotTellALineJoinedInsideItsFirstIntegerDigitsFromAGoodOne) {
  // A known limit of the sketch's format (no start marker, no checksum): "4324.78;" seen from its
  // third byte is "24.78;", a well-formed field. Only sensor ID 1 can be hit, and only when the
  // host joins the stream within that field's leading digits.
  FsrReadings fsr{};
  fsr[0] = 1000;
  const std::string line = encode_frame(fsr, PressureReadings{1, 2, 3});
  ASSERT_EQ(field_of(line, 0), "4324.78");
  ThesisDecoder decoder;
  const Collected out = feed_whole(decoder, line.substr(2));
  ASSERT_EQ(out.frames.size(), 1u);
  EXPECT_FLOAT_EQ(out.frames[0].conductance_us[0], 24.78f);
}

TEST(ThesisDecoder, AfterResyncSkipsTheJoinedLineSilentlyAndKeepsTheNextOne) {
  // This is why SerialLink calls resync() whenever it opens the port.
  FsrReadings fsr{};
  fsr[0] = 1000;
  const std::string line = encode_frame(fsr, PressureReadings{1, 2, 3});
  ThesisDecoder decoder;
  decoder.resync();
  const Collected out = feed_whole(decoder, line.substr(2) + line);
  ASSERT_EQ(out.frames.size(), 1u);
  EXPECT_FLOAT_EQ(out.frames[0].conductance_us[0], 4324.78f);
  EXPECT_EQ(decoder.stats().dropped_total(), 0u);
}

TEST(ThesisDecoderDrops, NothingForAPartLineNotYetEnded) {
  const std::string line = good_line(42);
  ThesisDecoder decoder;
  const Collected out = feed_whole(decoder, line.substr(0, line.size() - 1));
  EXPECT_TRUE(out.frames.empty());
  EXPECT_EQ(decoder.stats().dropped_total(), 0u);
  EXPECT_EQ(feed_whole(decoder, "\n").frames.size(), 1u);
}

// ---- Commands ---------------------------------------------------------------------------------

TEST(ValveCommands, EncodeAsTheSketchsTwoCharacters) {
  EXPECT_EQ(encode_command(ValveCommand::kClose), (std::array<std::uint8_t, 2>{'0', '0'}));
  EXPECT_EQ(encode_command(ValveCommand::kDeflate), (std::array<std::uint8_t, 2>{'0', '1'}));
  EXPECT_EQ(encode_command(ValveCommand::kInflate), (std::array<std::uint8_t, 2>{'1', '1'}));
}

TEST(ValveCommands, AreInterpretedAsTheSketchDoes) {
  for (const ValveCommand command :
       {ValveCommand::kClose, ValveCommand::kDeflate, ValveCommand::kInflate}) {
    const auto bytes = encode_command(command);
    EXPECT_EQ(interpret_command(bytes[0], bytes[1]), command);
  }
  EXPECT_EQ(interpret_command('1', '0'), ValveCommand::kDeflate);
  EXPECT_EQ(interpret_command('0', -1), std::nullopt);
  EXPECT_EQ(interpret_command('1', -1), std::nullopt);
  EXPECT_EQ(interpret_command(-1, -1), std::nullopt);
  EXPECT_EQ(interpret_command('2', '0'), std::nullopt);
  EXPECT_EQ(interpret_command('\n', '0'), std::nullopt);
}

TEST(ValveCommands, ParseBackFromTheirNames) {
  for (const ValveCommand command :
       {ValveCommand::kClose, ValveCommand::kDeflate, ValveCommand::kInflate}) {
    EXPECT_EQ(parse_valve_command(to_string(command)), command);
  }
  EXPECT_EQ(to_string(ValveCommand::kClose), "close");
  EXPECT_EQ(to_string(ValveCommand::kDeflate), "deflate");
  EXPECT_EQ(to_string(ValveCommand::kInflate), "inflate");
  EXPECT_EQ(parse_valve_command("open"), std::nullopt);
  EXPECT_EQ(parse_valve_command("Close"), std::nullopt);
  EXPECT_EQ(parse_valve_command(""), std::nullopt);
}

}  // namespace
}  // namespace firmware_bridge::thesis
