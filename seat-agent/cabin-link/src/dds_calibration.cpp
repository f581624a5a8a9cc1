#include "dds_calibration.hpp"

#include <algorithm>

#include "dds_idl.hpp"
#include "proto/samples.hpp"
#include "proto/validate.hpp"

namespace seat_agent::dds_link {
namespace {

// An unanswered calibration request is repeated, the period doubling from resend_period up to
// this: a hub that is down for long is asked twice a minute.
constexpr std::chrono::milliseconds kMaxRequestPeriod{30'000};

}  // namespace

CalibrationRequester::CalibrationRequester(Options options, Write<cabin::CalibrationRequest> write,
                                           Log log)
    : options_(std::move(options)), write_(std::move(write)), log_(std::move(log)) {}

void CalibrationRequester::start(CalibrationSource source, Clock::time_point now) {
  if (source != CalibrationSource::kFactory) return;
  open_ = options_.seat_id + "-" + std::to_string(options_.boot_ms) + "-req";
  backoff_ = options_.resend_period;
  write_request();
  next_ = now + backoff_;
  log_(EventLevel::kInfo, "cabin",
       "no calibration of its own (mat factory default): asking the hub for seat " +
           options_.seat_id + "'s stored set");
}

void CalibrationRequester::on_tick(CalibrationSource source, std::size_t hub_readers,
                                   Clock::time_point now) {
  // A hub (re)appearing: ask at once rather than at the next back-off step.
  if (open_ && hub_readers > hub_readers_) {
    backoff_ = options_.resend_period;
    next_ = now;
  }
  hub_readers_ = hub_readers;
  if (!open_ || now < next_) return;
  if (source != CalibrationSource::kFactory) {
    log_(EventLevel::kInfo, "cabin",
         "calibration request " + *open_ + " withdrawn: the seat has its own now (" +
             std::string(to_string(source)) + ")");
    open_.reset();
    return;
  }
  // Unanswered: the hub is down, not matched yet, or its answer was refused. Ask again, less
  // often each time.
  write_request();
  next_ = now + backoff_;
  backoff_ = std::min(2 * backoff_, kMaxRequestPeriod);
}

void CalibrationRequester::on_restore(AgentPort& agent, const cabin::CalibrationRestore& m) {
  const std::string id = m.request_id().to_string();
  const bool answers_open = open_ && id == *open_;
  // A second answer to a request the hub answered "none": it has learned this seat's unit since
  // (the SeatUnit reached it after the request) and found the unit's set.
  const bool answers_again = m.found() && answered_none_ && id == *answered_none_;
  if (!answers_open && !answers_again) return;
  open_.reset();
  answered_none_.reset();
  if (!m.found()) {
    answered_none_ = id;
    log_(EventLevel::kInfo, "cabin",
         "the hub has no calibration set to restore (" + m.message().to_string() +
             "): the mat's factory default stays");
    return;
  }
  if (agent.current_status().calibration.source != CalibrationSource::kFactory) return;
  const AgentReply reply = agent.handle(restore_request(m), "hub");
  if (reply.result.ok) {
    log_(EventLevel::kInfo, "cabin", "restored from the hub: " + reply.result.note);
  } else {
    log_(EventLevel::kWarn, "cabin", reply.result.error);
  }
}

void CalibrationRequester::write_request() {
  cabin::CalibrationRequest q;
  q.seat_id(options_.seat_id);
  q.request_id(*open_);
  q.mat_name(bounded(options_.mat_name, cabin::MAT_NAME_MAX));
  q.agent_time_ms(proto::wall_clock_ms());
  if (std::string why = proto::validate(q); !why.empty()) {
    log_(EventLevel::kError, "cabin", "calibration request not sent: " + why);
    open_.reset();
    return;
  }
  write_(q);
}

}  // namespace seat_agent::dds_link
