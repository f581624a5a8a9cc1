// The control protocol's requests checked (hub_service/control_request.hpp). Kept apart from
// the Hub: it needs no hub, no database and no DDS, so it can be tested and fuzzed alone.
#include <algorithm>
#include <initializer_list>
#include <string_view>

#include "hub_service/control_request.hpp"
#include "proto/validate.hpp"

namespace cabin_hub {
namespace {

using nlohmann::json;

Reply bad_request(std::string message) {
  Reply r;
  r.error = RequestError::kBadRequest;
  r.message = std::move(message);
  return r;
}

// A request's fields, each check giving the Reply that says what is wrong.
class Fields {
 public:
  explicit Fields(const json& request) : request_(request) {}

  // The string `key` into out; when absent, an error if required, else out stays as it is.
  std::optional<Reply> text(const char* key, bool required, std::string& out) const {
    auto it = request_.find(key);
    if (it == request_.end()) {
      if (!required) return std::nullopt;
      return bad_request(std::string("missing \"") + key + "\"");
    }
    if (!it->is_string()) return bad_request(std::string("\"") + key + "\" must be a string");
    out = it->get<std::string>();
    return std::nullopt;
  }

  // A typo in a key must not silently drop what the crew meant: a key beyond cmd, actor, id and
  // these is an error.
  std::optional<Reply> only(std::initializer_list<std::string_view> keys) const {
    for (const auto& [key, unused] : request_.items()) {
      if (key == "cmd" || key == "actor" || key == "id") continue;
      if (std::find(keys.begin(), keys.end(), key) == keys.end()) {
        return bad_request("unknown key \"" + key + "\" in this request");
      }
    }
    return std::nullopt;
  }

  const json& request() const { return request_; }

 private:
  const json& request_;
};

// Each command's keys into r, or what is wrong with them.
std::optional<Reply> lockout_fields(const Fields& f, ControlRequest& r) {
  if (auto bad = f.only({"on", "reason"})) return bad;
  auto on = f.request().find("on");
  if (on == f.request().end() || !on->is_boolean()) {
    return bad_request("\"on\" must be true or false");
  }
  r.on = on->get<bool>();
  return f.text("reason", r.on, r.reason);
}

std::optional<Reply> assign_fields(const Fields& f, ControlRequest& r) {
  if (auto bad = f.only({"seat", "passenger", "model", "lumbar"})) return bad;
  std::string model;
  if (auto bad = f.text("seat", true, r.seat)) return bad;
  if (auto bad = f.text("passenger", true, r.passenger)) return bad;
  if (auto bad = f.text("model", false, model)) return bad;
  if (!model.empty()) r.model = std::move(model);
  if (auto it = f.request().find("lumbar"); it != f.request().end()) {
    if (!it->is_number()) return bad_request("\"lumbar\" must be a number");
    r.lumbar = it->get<double>();
  }
  return std::nullopt;
}

std::optional<Reply> command_fields(const Fields& f, const std::string& cmd, ControlRequest& r) {
  using C = ControlCommand;
  if (cmd == "status" || cmd == "reset_depressurization") {
    r.command = cmd == "status" ? C::kStatus : C::kResetDepressurization;
    return f.only({});
  }
  if (cmd == "phase") {
    r.command = C::kPhase;
    if (auto bad = f.only({"phase"})) return bad;
    return f.text("phase", true, r.phase);
  }
  if (cmd == "lockout") {
    r.command = C::kLockout;
    return lockout_fields(f, r);
  }
  if (cmd == "assign") {
    r.command = C::kAssign;
    return assign_fields(f, r);
  }
  if (cmd == "clear" || cmd == "reset") {
    r.command = cmd == "clear" ? C::kClear : C::kReset;
    if (auto bad = f.only({"seat"})) return bad;
    return f.text("seat", true, r.seat);
  }
  if (cmd == "erase") {
    r.command = C::kErase;
    if (auto bad = f.only({"passenger"})) return bad;
    return f.text("passenger", true, r.passenger);
  }
  if (cmd == "manifest") {
    r.command = C::kManifest;
    if (auto bad = f.only({"passengers"})) return bad;
    auto it = f.request().find("passengers");
    if (it == f.request().end() || !it->is_array()) {
      return bad_request("\"passengers\" must be an array of passenger ids");
    }
    for (std::size_t i = 0; i < it->size(); ++i) {
      if (!(*it)[i].is_string()) {
        return bad_request("passengers[" + std::to_string(i) + "] must be a string");
      }
      r.passengers.push_back((*it)[i].get<std::string>());
    }
    return std::nullopt;
  }
  if (cmd == "load_profiles") {
    r.command = C::kLoadProfiles;
    if (auto bad = f.only({"profiles"})) return bad;
    auto it = f.request().find("profiles");
    if (it == f.request().end() || !it->is_array()) {
      return bad_request("\"profiles\" must be an array");
    }
    r.profiles = *it;
    return std::nullopt;
  }
  if (cmd == "import_calibration") {
    r.command = C::kImportCalibration;
    if (auto bad = f.only({"set"})) return bad;
    auto it = f.request().find("set");
    if (it == f.request().end() || !it->is_object()) {
      return bad_request("\"set\" must be an object (a unit's calibration set)");
    }
    r.set = *it;
    return std::nullopt;
  }
  if (cmd == "maintain") {
    r.command = C::kMaintain;
    if (auto bad = f.only({"seat", "kind"})) return bad;
    if (auto bad = f.text("seat", true, r.seat)) return bad;
    return f.text("kind", true, r.kind);
  }
  return bad_request("unknown cmd \"" + cmd +
                     "\" (status, phase, lockout, assign, clear, erase, manifest, load_profiles, "
                     "import_calibration, maintain, reset, reset_depressurization)");
}

}  // namespace

std::variant<ControlRequest, Reply> parse_control_request(const json& request) {
  if (!request.is_object()) return bad_request("a request is a JSON object");
  const Fields fields(request);
  ControlRequest r;
  std::string cmd;
  if (auto bad = fields.text("cmd", true, cmd)) return std::move(*bad);
  if (auto bad = fields.text("actor", false, r.actor)) return std::move(*bad);
  if (r.actor.empty() || r.actor.size() > 128 || !proto::is_valid_token(r.actor)) {
    return bad_request("actor must be 1..128 characters without spaces");
  }
  if (auto bad = command_fields(fields, cmd, r)) return std::move(*bad);
  return r;
}

}  // namespace cabin_hub
