// A streaming frame decoder: bytes in, in any chunking; good frames out through a callback.
//
//   auto decoder = firmware_bridge::make_decoder(Protocol::kV1);
//   decoder->feed(bytes, [&](const BoardFrame& frame) { ... });
//   decoder->stats().dropped_by(DropReason::kBadCrc);
//
// Malformed input never throws: it is dropped, counted by reason, and the decoder resynchronises
// at the next frame boundary (line end or COBS delimiter).
#pragma once

#include <cstdint>
#include <functional>
#include <memory>
#include <span>

#include "firmware_bridge/board_frame.hpp"
#include "firmware_bridge/decoder_stats.hpp"

namespace firmware_bridge {

using FrameCallback = std::function<void(const BoardFrame&)>;

class Decoder {
 public:
  virtual ~Decoder() = default;
  virtual void feed(std::span<const std::uint8_t> bytes, const FrameCallback& on_frame) = 0;
  virtual const DecoderStats& stats() const = 0;
  virtual Protocol protocol() const = 0;
  // The byte stream is joining mid-frame (the port was just opened): discard up to the next frame
  // boundary without counting it as a drop. A text line joined inside its first number would
  // otherwise parse as a good frame with a wrong first reading.
  virtual void resync() {}
};

std::unique_ptr<Decoder> make_decoder(Protocol protocol);

}  // namespace firmware_bridge
