// The control protocol (docs/cabin-hub.md): one JSON object per request, {"cmd": ...,
// "actor": ..., "id": ..., <the command's keys>}, checked here and handed to the Hub's requests.
#include <algorithm>
#include <initializer_list>

#include "hub_service/hub_service.hpp"
#include "internal/shared.hpp"

namespace cabin_hub {
namespace {

using detail::failure;
using nlohmann::json;

// A request's fields, each check giving the Reply that says what is wrong.
class Fields {
 public:
  explicit Fields(const json& request) : request_(request) {}

  // The string `key` into out; when absent, an error if required, else out stays as it is.
  std::optional<Reply> text(const char* key, bool required, std::string& out) const {
    auto it = request_.find(key);
    if (it == request_.end()) {
      if (!required) return std::nullopt;
      return failure(RequestError::kBadRequest, std::string("missing \"") + key + "\"");
    }
    if (!it->is_string()) {
      return failure(RequestError::kBadRequest, std::string("\"") + key + "\" must be a string");
    }
    out = it->get<std::string>();
    return std::nullopt;
  }

  // A typo in a key must not silently drop what the crew meant: a key beyond cmd, actor, id and
  // these is an error.
  std::optional<Reply> only(std::initializer_list<std::string_view> keys) const {
    for (const auto& [key, unused] : request_.items()) {
      if (key == "cmd" || key == "actor" || key == "id") continue;
      if (std::find(keys.begin(), keys.end(), key) == keys.end()) {
        return failure(RequestError::kBadRequest, "unknown key \"" + key + "\" in this request");
      }
    }
    return std::nullopt;
  }

  const json& request() const { return request_; }

 private:
  const json& request_;
};

struct Call {
  Hub& hub;
  const Fields& fields;
  const std::string& actor;
  TimeMs now_ms;
};

Reply status_request(const Call& c) {
  if (auto bad = c.fields.only({})) return std::move(*bad);
  Reply r;
  r.result = c.hub.status(c.now_ms);
  return r;
}

Reply phase_request(const Call& c) {
  std::string phase;
  if (auto bad = c.fields.only({"phase"})) return std::move(*bad);
  if (auto bad = c.fields.text("phase", true, phase)) return std::move(*bad);
  return c.hub.request_phase(phase, c.actor, c.now_ms);
}

Reply lockout_request(const Call& c) {
  if (auto bad = c.fields.only({"on", "reason"})) return std::move(*bad);
  auto on = c.fields.request().find("on");
  if (on == c.fields.request().end() || !on->is_boolean()) {
    return failure(RequestError::kBadRequest, "\"on\" must be true or false");
  }
  std::string reason;
  if (auto bad = c.fields.text("reason", on->get<bool>(), reason)) return std::move(*bad);
  return c.hub.request_lockout(on->get<bool>(), reason, c.actor, c.now_ms);
}

Reply assign_request(const Call& c) {
  if (auto bad = c.fields.only({"seat", "passenger", "model", "lumbar"})) return std::move(*bad);
  std::string seat;
  std::string passenger;
  std::string model;
  if (auto bad = c.fields.text("seat", true, seat)) return std::move(*bad);
  if (auto bad = c.fields.text("passenger", true, passenger)) return std::move(*bad);
  if (auto bad = c.fields.text("model", false, model)) return std::move(*bad);
  std::optional<double> lumbar;
  if (auto it = c.fields.request().find("lumbar"); it != c.fields.request().end()) {
    if (!it->is_number()) return failure(RequestError::kBadRequest, "\"lumbar\" must be a number");
    lumbar = it->get<double>();
  }
  return c.hub.assign_passenger(seat, passenger,
                                model.empty() ? std::nullopt : std::optional<std::string>(model),
                                lumbar, c.actor, c.now_ms);
}

Reply seat_request(const Call& c, bool clear) {
  std::string seat;
  if (auto bad = c.fields.only({"seat"})) return std::move(*bad);
  if (auto bad = c.fields.text("seat", true, seat)) return std::move(*bad);
  return clear ? c.hub.clear_passenger(seat, c.actor, c.now_ms)
               : c.hub.reset_faults(seat, c.actor, c.now_ms);
}

Reply maintain_request(const Call& c) {
  std::string seat;
  std::string kind;
  if (auto bad = c.fields.only({"seat", "kind"})) return std::move(*bad);
  if (auto bad = c.fields.text("seat", true, seat)) return std::move(*bad);
  if (auto bad = c.fields.text("kind", true, kind)) return std::move(*bad);
  return c.hub.start_maintenance(seat, kind, c.actor, c.now_ms);
}

Reply reset_depressurization_request(const Call& c) {
  if (auto bad = c.fields.only({})) return std::move(*bad);
  return c.hub.reset_depressurization(c.actor, c.now_ms);
}

}  // namespace

Reply Hub::handle_request(const json& request, TimeMs now_ms, const json& caller) {
  caller_ = caller;
  Reply reply = dispatch_request(request, now_ms);
  caller_ = nullptr;
  return reply;
}

Reply Hub::dispatch_request(const json& request, TimeMs now_ms) {
  if (!request.is_object()) return failure(RequestError::kBadRequest, "a request is a JSON object");
  const Fields fields(request);
  std::string cmd;
  std::string actor = "crew";
  if (auto bad = fields.text("cmd", true, cmd)) return std::move(*bad);
  if (auto bad = fields.text("actor", false, actor)) return std::move(*bad);
  if (actor.empty() || actor.size() > 128 || !proto::is_valid_token(actor)) {
    return failure(RequestError::kBadRequest, "actor must be 1..128 characters without spaces");
  }
  const Call call{*this, fields, actor, now_ms};
  if (cmd == "status") return status_request(call);
  if (cmd == "phase") return phase_request(call);
  if (cmd == "lockout") return lockout_request(call);
  if (cmd == "assign") return assign_request(call);
  if (cmd == "clear" || cmd == "reset") return seat_request(call, cmd == "clear");
  if (cmd == "maintain") return maintain_request(call);
  if (cmd == "reset_depressurization") return reset_depressurization_request(call);
  return failure(RequestError::kBadRequest,
                 "unknown cmd \"" + cmd +
                     "\" (status, phase, lockout, assign, clear, maintain, reset, "
                     "reset_depressurization)");
}

}  // namespace cabin_hub
