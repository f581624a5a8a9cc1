#include "firmware_bridge/board_frame.hpp"

#include "firmware_bridge/thesis_protocol.hpp"
#include "firmware_bridge/v1_protocol.hpp"

namespace firmware_bridge {

std::string_view to_string(Protocol protocol) {
  switch (protocol) {
    case Protocol::kThesis:
      return "thesis";
    case Protocol::kV1:
      return "v1";
  }
  return "unknown";
}

std::optional<Protocol> parse_protocol(std::string_view text) {
  if (text == "thesis") return Protocol::kThesis;
  if (text == "v1") return Protocol::kV1;
  return std::nullopt;
}

std::uint32_t default_baud(Protocol protocol) {
  return protocol == Protocol::kThesis ? thesis::kDefaultBaud : v1::kDefaultBaud;
}

std::unique_ptr<Decoder> make_decoder(Protocol protocol) {
  if (protocol == Protocol::kThesis) return std::make_unique<thesis::ThesisDecoder>();
  return std::make_unique<v1::V1Decoder>();
}

}  // namespace firmware_bridge
