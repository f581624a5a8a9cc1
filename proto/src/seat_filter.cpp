#include "proto/seat_filter.hpp"

#include <atomic>
#include <cstring>

#include "proto/validate.hpp"

namespace proto {
namespace dds = eprosima::fastdds::dds;
using ReturnCode_t = eprosima::fastrtps::types::ReturnCode_t;

namespace {

std::atomic<std::uint64_t> g_evaluations{0};

#pragma GCC diagnostic push
#pragma GCC diagnostic ignored "-Wnon-virtual-dtor"  // see SeatFilterFactory
class SeatFilter final : public dds::IContentFilter {
 public:
  explicit SeatFilter(std::string seat_id) : seat_id_(std::move(seat_id)) {}
  void set(std::string seat_id) { seat_id_ = std::move(seat_id); }

  bool evaluate(const SerializedPayload& payload, const FilterSampleInfo& /*info*/,
                const GUID_t& /*reader*/) const override {
    g_evaluations.fetch_add(1, std::memory_order_relaxed);
    const std::optional<std::string_view> id = leading_seat_id(payload.data, payload.length);
    return id && *id == seat_id_;
  }

 private:
  std::string seat_id_;
};
#pragma GCC diagnostic pop

// '12C' -> 12C, when it is a seat id.
std::optional<std::string> seat_of_parameter(const char* parameter) {
  if (parameter == nullptr) return std::nullopt;
  const std::string_view p(parameter);
  if (p.size() < 2 || p.front() != '\'' || p.back() != '\'') return std::nullopt;
  std::string id(p.substr(1, p.size() - 2));
  if (!is_valid_seat_id(id)) return std::nullopt;
  return id;
}

}  // namespace

std::uint64_t seat_filter_evaluations() { return g_evaluations.load(); }

std::string seat_filter_parameter(std::string_view seat_id) {
  return "'" + std::string(seat_id) + "'";
}

std::optional<std::string_view> leading_seat_id(const unsigned char* data, std::size_t length) {
  // Encapsulation (RTPS 10.5): 0x0000 CDR big endian, 0x0001 CDR little endian; then 2 bytes of
  // options. A CDR string: uint32 length counting its NUL, the characters, the NUL.
  constexpr std::size_t kHeader = 4;
  if (data == nullptr || length < kHeader + 4 || data[0] != 0 || data[1] > 1) return std::nullopt;
  const bool little = data[1] == 1;
  const unsigned char* n = data + kHeader;
  const std::uint32_t size = little ? (std::uint32_t{n[0]} | std::uint32_t{n[1]} << 8 |
                                       std::uint32_t{n[2]} << 16 | std::uint32_t{n[3]} << 24)
                                    : (std::uint32_t{n[3]} | std::uint32_t{n[2]} << 8 |
                                       std::uint32_t{n[1]} << 16 | std::uint32_t{n[0]} << 24);
  if (size == 0 || size > length - kHeader - 4) return std::nullopt;
  const char* chars = reinterpret_cast<const char*>(n + 4);
  if (chars[size - 1] != '\0') return std::nullopt;
  // A NUL before the end: the generated type reads the id only up to it, so no id both agree on.
  if (std::memchr(chars, '\0', size - 1) != nullptr) return std::nullopt;
  // Longer than SeatId's bound: the generated type keeps only the first characters, so again no
  // id both agree on.
  if (size - 1 > cabin::SeatId::max_size) return std::nullopt;
  return std::string_view(chars, size - 1);
}

ReturnCode_t SeatFilterFactory::create_content_filter(const char* filter_class_name,
                                                      const char* /*type_name*/,
                                                      const dds::TopicDataType* /*data_type*/,
                                                      const char* filter_expression,
                                                      const ParameterSeq& filter_parameters,
                                                      dds::IContentFilter*& filter_instance) {
  if (filter_class_name == nullptr || std::strcmp(filter_class_name, kSeatFilterClass) != 0 ||
      filter_expression == nullptr || filter_expression != kSeatFilterExpression ||
      filter_parameters.length() != 1) {
    return ReturnCode_t::RETCODE_BAD_PARAMETER;
  }
  std::optional<std::string> seat = seat_of_parameter(filter_parameters[0]);
  if (!seat) return ReturnCode_t::RETCODE_BAD_PARAMETER;
  // An existing filter is updated in place (new parameters for the same reader).
  if (auto* existing = dynamic_cast<SeatFilter*>(filter_instance)) {
    existing->set(std::move(*seat));
  } else {
    filter_instance = new SeatFilter(std::move(*seat));
  }
  return ReturnCode_t::RETCODE_OK;
}

ReturnCode_t SeatFilterFactory::delete_content_filter(const char* /*filter_class_name*/,
                                                      dds::IContentFilter* filter_instance) {
  delete dynamic_cast<SeatFilter*>(filter_instance);
  return ReturnCode_t::RETCODE_OK;
}

}  // namespace proto
