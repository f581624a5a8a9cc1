#include "cabin_panel/panel_server.hpp"

#include <atomic>
#include <boost/asio.hpp>
#include <boost/asio/ssl.hpp>
#include <boost/beast.hpp>
#include <boost/beast/ssl.hpp>
#include <deque>
#include <filesystem>
#include <list>
#include <map>
#include <optional>

#include "cabin_panel/accounts.hpp"
#include "cabin_panel/actions.hpp"
#include "cabin_panel/alarm_book.hpp"
#include "cabin_panel/cabin_view.hpp"
#include "cabin_panel/maintenance_view.hpp"
#include "cabin_panel/panel_dds.hpp"
#include "cabin_panel/pressure_trend.hpp"
#include "cabin_panel/seat_layout.hpp"
#include "common/files.hpp"
#include "common/local_control.hpp"
#include "common/service_notify.hpp"
#include "hub_runtime/control_socket.hpp"
#include "pki/names.hpp"

namespace cabin_panel {

namespace beast = boost::beast;
namespace http = beast::http;
namespace asio = boost::asio;
namespace ssl = asio::ssl;
using tcp = asio::ip::tcp;
using nlohmann::json;

namespace {

std::string_view sv(beast::string_view v) { return {v.data(), v.size()}; }

// __Host-: the browser keeps it only if Secure, Path=/ and without Domain: no other host on the
// cabin network can set or read it.
constexpr std::string_view kCookieName = "__Host-panel";
constexpr std::size_t kBodyLimitBytes = 16 * 1024;
constexpr std::size_t kMaxHashesInFlight = 4;  // logins beyond this wait for the CPU: 503
constexpr auto kReadTimeout = std::chrono::seconds(30);
constexpr auto kHeartbeatPeriod = std::chrono::seconds(15);
constexpr int kPollTimeoutMs = 2000;
// The kernel's share of a live client's backlog: past it the panel's own queue fills, and a
// client that lets that fill too is dropped.
constexpr int kStreamSendBufferBytes = 32 * 1024;

struct StaticFile {
  std::string type;
  std::string body;
};

std::string content_type(const std::filesystem::path& p) {
  const std::string ext = p.extension().string();
  if (ext == ".html") return "text/html; charset=utf-8";
  if (ext == ".js") return "text/javascript; charset=utf-8";
  if (ext == ".css") return "text/css; charset=utf-8";
  if (ext == ".svg") return "image/svg+xml";
  if (ext == ".json") return "application/json";
  if (ext == ".png") return "image/png";
  return "application/octet-stream";
}

std::map<std::string, StaticFile> load_web(const std::string& dir) {
  std::map<std::string, StaticFile> files;
  std::error_code ec;
  for (const auto& entry : std::filesystem::recursive_directory_iterator(dir, ec)) {
    if (!entry.is_regular_file()) continue;
    const std::optional<std::string> body = common::read_file(entry.path().string());
    if (!body) throw std::runtime_error(entry.path().string() + ": cannot read");
    const std::string url = "/" + std::filesystem::relative(entry.path(), dir).generic_string();
    files[url] = {content_type(entry.path()), *body};
  }
  if (ec) throw std::runtime_error(dir + ": cannot read the web directory: " + ec.message());
  if (!files.contains("/index.html")) throw std::runtime_error(dir + ": no index.html");
  return files;
}

std::string cookie_value(std::string_view header, std::string_view name) {
  std::size_t pos = 0;
  while (pos < header.size()) {
    std::size_t end = header.find(';', pos);
    if (end == std::string_view::npos) end = header.size();
    std::string_view part = header.substr(pos, end - pos);
    while (!part.empty() && part.front() == ' ') part.remove_prefix(1);
    if (part.size() > name.size() && part.substr(0, name.size()) == name &&
        part[name.size()] == '=') {
      return std::string(part.substr(name.size() + 1));
    }
    pos = end + 1;
  }
  return {};
}

std::map<std::string, std::string> query_of(std::string_view target) {
  std::map<std::string, std::string> out;
  const std::size_t q = target.find('?');
  if (q == std::string_view::npos) return out;
  std::string_view rest = target.substr(q + 1);
  while (!rest.empty()) {
    const std::size_t amp = rest.find('&');
    const std::string_view pair = rest.substr(0, amp);
    const std::size_t eq = pair.find('=');
    if (eq != std::string_view::npos) {
      out[std::string(pair.substr(0, eq))] = std::string(pair.substr(eq + 1));
    }
    if (amp == std::string_view::npos) break;
    rest.remove_prefix(amp + 1);
  }
  return out;
}

}  // namespace

class HttpSession;

struct PanelServer::Impl {
  Impl(PanelOptions o, PanelLog& l);

  // Declared before the io_context, so they outlive the handlers it destroys (a session's
  // destructor counts itself out).
  PanelOptions options;
  PanelLog& log;
  std::size_t connections = 0;
  ssl::context tls{ssl::context::tls_server};
  asio::io_context ioc{1};
  tcp::acceptor acceptor{ioc};
  asio::signal_set signals{ioc, SIGINT, SIGTERM};
  asio::steady_timer poll_timer{ioc};
  asio::steady_timer heartbeat_timer{ioc};
  asio::steady_timer keepalive_timer{ioc};
  asio::thread_pool poll_pool{1};
  asio::thread_pool work_pool{2};

  Accounts accounts;
  Account dummy_account;  // an unknown user costs the same hash as a known one
  SessionStore sessions;
  LoginRateLimiter limiter;
  AlarmBook alarms;
  PressureTrend trend{TrendLimits{}};
  SeatLayout layout;
  bool layout_from_status = true;
  std::map<std::string, StaticFile> web;

  json status = json::object();
  json view = json::object();
  std::string view_text;  // the last view sent, to send only changes
  bool poll_in_flight = false;
  bool ask_again = false;  // a reason to ask the hub came while a request was out
  std::size_t hashes_in_flight = 0;
  std::list<std::shared_ptr<HttpSession>> streams;  // the live clients: held here, not by I/O
  std::uint64_t events_sent = 0;
  std::uint64_t clients_dropped = 0;
  // Under systemd: READY=1 once listening, WATCHDOG=1 from this thread's timer, so a stuck
  // io_context (the thread that owns all state) is a hang the service manager sees.
  common::ServiceNotifier notify{
      common::ServiceNotifier::from_environment([this](const std::string& error) {
        log.event("warn", "notify_failed", {{"error", error}});
      })};
  // Set by a DDS thread when a seat's sample arrived and the server has not yet looked: one post
  // however many samples arrive meanwhile.
  std::atomic<bool> live_pending{false};
  // Last: destroyed first, so no DDS callback posts into what is gone.
  std::unique_ptr<PanelDds> dds;

  void start();
  void accept();
  void poll();     // ask the hub now and again after poll_ms
  void ask_hub();  // a status request now, unless one is out
  void on_status(const cabin_hub::ControlReply& reply);
  void broadcast(const std::string& event_text);
  std::list<std::shared_ptr<HttpSession>>::iterator deliver(
      std::list<std::shared_ptr<HttpSession>>::iterator it, const std::string& text);
  void heartbeat();
  void keep_alive();
  void on_live_change();  // a DDS thread's
  void push_live();       // to each live client whose seat has moved
  nlohmann::json live_of(const std::string& seat) const;
  std::string event_text(std::string_view name, const json& data) const;
  json full_view() const;
  std::int64_t now_ms() const { return common::wall_clock_ms(); }

  void route(const std::shared_ptr<HttpSession>& s, http::request<http::string_body>&& req);
  void login(const std::shared_ptr<HttpSession>& s, const http::request<http::string_body>& req);
  void action(const std::shared_ptr<HttpSession>& s, const http::request<http::string_body>& req,
              const Session& session, Action a, const std::string& seat);
  void maintenance(const std::shared_ptr<HttpSession>& s,
                   const http::request<http::string_body>& req, std::string_view what);
};

using Response = http::response<http::string_body>;

// One TLS connection: requests in order, keep-alive; or, once it asks for /api/events, a live
// stream with a bounded queue.
class HttpSession : public std::enable_shared_from_this<HttpSession> {
 public:
  HttpSession(tcp::socket socket, PanelServer::Impl* app)
      : stream_(std::move(socket), app->tls), app_(app) {
    boost::system::error_code ec;
    const auto ep = beast::get_lowest_layer(stream_).socket().remote_endpoint(ec);
    remote_ = ec ? "?" : ep.address().to_string();
    ++app_->connections;
  }
  ~HttpSession() { --app_->connections; }

  const std::string& remote() const { return remote_; }
  const std::string& stream_token() const { return stream_token_; }
  // The seat whose live readings this stream carries ("" none), and their change count sent.
  const std::string& watched_seat() const { return watched_seat_; }
  void watch(std::string seat) { watched_seat_ = std::move(seat); }
  std::uint64_t live_sent = 0;

  void start() {
    beast::get_lowest_layer(stream_).expires_after(std::chrono::seconds(10));
    stream_.async_handshake(ssl::stream_base::server,
                            [self = shared_from_this()](beast::error_code ec) {
                              if (!ec) self->read();
                            });
  }

  void send(Response res) {
    res.prepare_payload();
    auto sp = std::make_shared<Response>(std::move(res));
    beast::get_lowest_layer(stream_).expires_after(kReadTimeout);
    http::async_write(stream_, *sp,
                      [self = shared_from_this(), sp](beast::error_code ec, std::size_t) {
                        if (ec) return;
                        if (sp->need_eof()) {
                          self->close();
                          return;
                        }
                        self->read();
                      });
  }

  // The stream's first bytes: the header, and the first event.
  void start_stream(std::string token, std::string first_event) {
    stream_token_ = std::move(token);
    streaming_ = true;
    beast::error_code ec;
    beast::get_lowest_layer(stream_).socket().set_option(
        asio::socket_base::send_buffer_size(kStreamSendBufferBytes), ec);
    push(
        "HTTP/1.1 200 OK\r\nContent-Type: text/event-stream\r\nCache-Control: no-store\r\n"
        "X-Content-Type-Options: nosniff\r\nConnection: close\r\n\r\n" +
        first_event);
  }

  // false: the client is too far behind and has been dropped.
  bool push(std::string text) {
    if (closed_) return false;
    if (queue_.size() >= app_->options.client_queue_events) {
      close();
      return false;
    }
    queue_.push_back(std::move(text));
    if (!writing_) write_next();
    return true;
  }

  void close() {
    if (closed_) return;
    closed_ = true;
    beast::error_code ec;
    beast::get_lowest_layer(stream_).socket().shutdown(tcp::socket::shutdown_both, ec);
    beast::get_lowest_layer(stream_).close();
  }
  bool closed() const { return closed_; }

 private:
  void read() {
    parser_.emplace();
    parser_->body_limit(kBodyLimitBytes);
    parser_->header_limit(8 * 1024);
    beast::get_lowest_layer(stream_).expires_after(kReadTimeout);
    http::async_read(stream_, buffer_, *parser_,
                     [self = shared_from_this()](beast::error_code ec, std::size_t) {
                       if (ec) return;  // closed, timed out, or too large: the connection goes
                       self->app_->route(self, self->parser_->release());
                     });
  }

  void write_next() {
    writing_ = true;
    beast::get_lowest_layer(stream_).expires_after(
        std::chrono::milliseconds(app_->options.client_write_timeout_ms));
    asio::async_write(stream_, asio::buffer(queue_.front()),
                      [self = shared_from_this()](beast::error_code ec, std::size_t) {
                        self->writing_ = false;
                        if (ec) {
                          self->close();
                          return;
                        }
                        self->queue_.pop_front();
                        if (!self->queue_.empty() && !self->closed_) self->write_next();
                      });
  }

  beast::ssl_stream<beast::tcp_stream> stream_;
  PanelServer::Impl* app_;
  beast::flat_buffer buffer_;
  std::optional<http::request_parser<http::string_body>> parser_;
  std::string remote_;
  std::string stream_token_;
  std::string watched_seat_;
  std::deque<std::string> queue_;
  bool writing_ = false;
  bool streaming_ = false;
  bool closed_ = false;
};

namespace {

Response make_response(http::status status, unsigned version, bool keep_alive) {
  Response res{status, version};
  res.set(http::field::server, "cabin-panel");
  res.set(http::field::cache_control, "no-store");
  res.set("X-Content-Type-Options", "nosniff");
  res.set("X-Frame-Options", "DENY");
  res.set("Referrer-Policy", "no-referrer");
  res.set("Strict-Transport-Security", "max-age=31536000");
  res.set("Content-Security-Policy",
          "default-src 'self'; img-src 'self' data:; style-src 'self'; script-src 'self'; "
          "connect-src 'self'; frame-ancestors 'none'; form-action 'self'; base-uri 'none'");
  res.keep_alive(keep_alive);
  return res;
}

Response json_response(http::status status, const http::request<http::string_body>& req,
                       const json& body) {
  Response res = make_response(status, req.version(), req.keep_alive());
  res.set(http::field::content_type, "application/json");
  res.body() = body.dump(-1, ' ', false, json::error_handler_t::replace);
  return res;
}

Response error_response(http::status status, const http::request<http::string_body>& req,
                        std::string_view error, std::string_view message) {
  return json_response(status, req, {{"ok", false}, {"error", error}, {"message", message}});
}

}  // namespace

PanelServer::Impl::Impl(PanelOptions o, PanelLog& l)
    : options(std::move(o)),
      log(l),
      sessions(options.session_limits, openssl_random),
      limiter(options.rate_limit) {
  tls.set_options(ssl::context::default_workarounds | ssl::context::no_sslv2 |
                  ssl::context::no_sslv3 | ssl::context::no_tlsv1 | ssl::context::no_tlsv1_1 |
                  ssl::context::single_dh_use);
  try {
    tls.use_certificate_chain_file(options.cert_file);
  } catch (const std::exception& e) {
    throw std::runtime_error(options.cert_file + ": not a usable certificate: " + e.what());
  }
  try {
    tls.use_private_key_file(options.key_file, ssl::context::pem);
  } catch (const std::exception& e) {
    throw std::runtime_error(options.key_file + ": not a usable private key: " + e.what());
  }
  const std::optional<std::string> text = common::read_file(options.accounts_file);
  if (!text) throw std::runtime_error(options.accounts_file + ": cannot read the accounts file");
  accounts = Accounts::parse(*text, options.accounts_file);
  dummy_account =
      make_account("nobody", Role::kViewer, "not-a-password", openssl_random(kSaltBytes));
  web = load_web(options.web_dir);
  if (!options.seat_map_file.empty()) {
    layout = make_layout(pki::read_seat_map(options.seat_map_file), options.layout);
    layout_from_status = false;
  } else {
    layout = make_layout({}, options.layout);
  }
  view = unreachable_view("not asked yet", layout, alarms.to_json());
  if (options.dds_enabled) {
    dds = std::make_unique<PanelDds>(
        PanelDdsOptions{.domain_id = options.dds_domain,
                        .cabin_network = options.dds_cabin_network,
                        .profiles_file = options.dds_profiles_file,
                        .security_dir = options.dds_security_dir,
                        .name = "cabin-panel",
                        .discovery = options.dds_discovery},
        [this] { on_live_change(); }, [this] { asio::post(ioc, [this] { ask_hub(); }); });
  }
  const tcp::endpoint ep(asio::ip::make_address(options.address), options.port);
  acceptor.open(ep.protocol());
  acceptor.set_option(asio::socket_base::reuse_address(true));
  acceptor.bind(ep);
  acceptor.listen();
}

void PanelServer::Impl::start() {
  signals.async_wait([self = this](beast::error_code ec, int) {
    if (!ec) self->ioc.stop();
  });
  accept();
  poll();
  heartbeat();
  notify.ready();
  keep_alive();
}

void PanelServer::Impl::accept() {
  acceptor.async_accept([self = this](beast::error_code ec, tcp::socket socket) {
    if (ec == asio::error::operation_aborted) return;
    if (!ec) {
      if (self->connections >= self->options.max_connections) {
        socket.close(ec);  // beyond the limit: refused, the others go on
      } else {
        std::make_shared<HttpSession>(std::move(socket), self)->start();
      }
    }
    self->accept();
  });
}

void PanelServer::Impl::poll() {
  ask_hub();
  poll_timer.expires_after(std::chrono::milliseconds(options.poll_ms));
  poll_timer.async_wait([self = this](beast::error_code ec) {
    if (!ec) self->poll();
  });
}

// One status request at a time; one asked for meanwhile is sent when it returns, so a burst of
// reasons to ask costs at most one request more.
void PanelServer::Impl::ask_hub() {
  if (poll_in_flight) {
    ask_again = true;
    return;
  }
  poll_in_flight = true;
  const std::string line =
      json{{"cmd", "status"}, {"deadline_ms", now_ms() + kPollTimeoutMs}}.dump();
  asio::post(poll_pool, [self = this, line] {
    cabin_hub::ControlReply reply =
        cabin_hub::control_request(self->options.control_socket, line, kPollTimeoutMs);
    asio::post(self->ioc, [self, reply = std::move(reply)] {
      self->poll_in_flight = false;
      self->on_status(reply);
      if (std::exchange(self->ask_again, false)) self->ask_hub();
    });
  });
}

void PanelServer::Impl::on_status(const cabin_hub::ControlReply& reply) {
  const std::int64_t now = now_ms();
  std::string why;
  json answer;
  if (reply.status != cabin_hub::ControlStatus::kOk) {
    why = reply.status == cabin_hub::ControlStatus::kNotRunning ? "not running: " + reply.error
                                                                : reply.error;
  } else {
    answer = json::parse(reply.line, nullptr, false);
    if (answer.is_discarded() || !answer.value("ok", false) || !answer.contains("result")) {
      why = "bad answer: " + reply.line.substr(0, 200);
    }
  }
  std::optional<TrendSample> sample;
  if (why.empty()) {
    status = std::move(answer["result"]);
    if (trend.add(now, status.value("cabin", json::object()))) sample = trend.last();
    alarms.update(status, now);
    if (layout_from_status) {
      try {
        layout = make_layout(status_seats(status), options.layout);
      } catch (const LayoutError& e) {
        log.event("warn", "layout_refused", {{"why", e.what()}});
      }
    }
    view = cabin_view(status, layout, alarms.to_json());
  } else {
    if (view.value("hub", json::object()).value("reachable", false)) {
      log.event("warn", "hub_unreachable", {{"why", why}});
    }
    status = json::object();
    alarms.hub_unreachable(why, now);
    view = unreachable_view(why, layout, alarms.to_json());
  }
  json compared = view;
  compared.erase("hub_time_ms");
  std::string text = compared.dump();
  if (text != view_text) {
    view_text = std::move(text);
    broadcast(event_text("cabin", view));
  }
  if (sample) broadcast(event_text("trend", PressureTrend::to_json(*sample)));
}

std::string PanelServer::Impl::event_text(std::string_view name, const json& data) const {
  return "event: " + std::string(name) +
         "\ndata: " + data.dump(-1, ' ', false, json::error_handler_t::replace) + "\n\n";
}

json PanelServer::Impl::full_view() const {
  json v = view;
  v["trend"] = trend.to_json();
  return v;
}

// One event to one live client: queued, or the client dropped for falling too far behind. The
// next client's position either way.
std::list<std::shared_ptr<HttpSession>>::iterator PanelServer::Impl::deliver(
    std::list<std::shared_ptr<HttpSession>>::iterator it, const std::string& text) {
  const std::shared_ptr<HttpSession>& s = *it;
  if (!s->push(text)) {
    ++clients_dropped;
    log.event("warn", "client_dropped", {{"remote", s->remote()}, {"why", "too far behind"}});
    return streams.erase(it);
  }
  ++events_sent;
  return std::next(it);
}

void PanelServer::Impl::broadcast(const std::string& text) {
  for (auto it = streams.begin(); it != streams.end();) {
    const std::shared_ptr<HttpSession>& s = *it;
    if (s->closed()) {
      it = streams.erase(it);
      continue;
    }
    it = deliver(it, text);
  }
}

void PanelServer::Impl::keep_alive() {
  const std::optional<std::chrono::steady_clock::duration> interval = notify.keepalive_interval();
  if (!interval) return;
  notify.tick(std::chrono::steady_clock::now());
  // Twice per interval: one late turn of the timer does not miss a keep-alive.
  keepalive_timer.expires_after(*interval / 2);
  keepalive_timer.async_wait([self = this](beast::error_code ec) {
    if (!ec) self->keep_alive();
  });
}

void PanelServer::Impl::heartbeat() {
  heartbeat_timer.expires_after(kHeartbeatPeriod);
  heartbeat_timer.async_wait([self = this](beast::error_code ec) {
    if (ec) return;
    const std::int64_t now = self->now_ms();
    self->sessions.remove_expired(now);
    // A stream whose session has ended (logout, expiry) is closed.
    for (const auto& s : self->streams) {
      if (!self->sessions.alive(s->stream_token(), now)) s->close();
    }
    self->broadcast(": keep-alive\n\n");
    self->heartbeat();
  });
}

void PanelServer::Impl::on_live_change() {
  if (live_pending.exchange(true)) return;
  asio::post(ioc, [self = this] {
    self->live_pending = false;
    self->push_live();
  });
}

json PanelServer::Impl::live_of(const std::string& seat) const {
  json out = dds ? dds->seat_json(seat, now_ms()) : json::object();
  out["seat"] = seat;
  return out;
}

void PanelServer::Impl::push_live() {
  if (!dds) return;
  std::map<std::string, std::pair<std::uint64_t, std::string>> events;  // one text per seat
  for (auto it = streams.begin(); it != streams.end();) {
    const std::shared_ptr<HttpSession>& s = *it;
    const std::string& seat = s->watched_seat();
    if (s->closed()) {
      it = streams.erase(it);
      continue;
    }
    if (seat.empty()) {
      ++it;
      continue;
    }
    auto e = events.find(seat);
    if (e == events.end()) {
      e = events.emplace(seat, std::pair{dds->changes(seat), std::string()}).first;
    }
    if (e->second.first == s->live_sent) {
      ++it;
      continue;
    }
    if (e->second.second.empty()) e->second.second = event_text("seat", live_of(seat));
    s->live_sent = e->second.first;
    it = deliver(it, e->second.second);
  }
}

void PanelServer::Impl::route(const std::shared_ptr<HttpSession>& s,
                              http::request<http::string_body>&& req) {
  const std::string target(sv(req.target()));
  const std::string path = target.substr(0, target.find('?'));
  const bool get = req.method() == http::verb::get || req.method() == http::verb::head;
  const bool post = req.method() == http::verb::post;

  if (get && !path.starts_with("/api/")) {
    const auto it = web.find(path == "/" ? "/index.html" : path);
    if (it == web.end())
      return s->send(error_response(http::status::not_found, req, "not_found", path));
    Response res = make_response(http::status::ok, req.version(), req.keep_alive());
    res.set(http::field::content_type, it->second.type);
    res.set(http::field::cache_control, "no-cache");
    res.body() = it->second.body;
    return s->send(std::move(res));
  }
  if (post) {
    // A cross-site page may post a form, never JSON without asking first (CORS preflight,
    // which this server never grants); and a browser names the page's origin on every POST.
    const auto origin = req.find(http::field::origin);
    if (origin != req.end() &&
        sv(origin->value()) != "https://" + std::string(sv(req[http::field::host]))) {
      return s->send(error_response(http::status::forbidden, req, "csrf",
                                    "the request comes from another origin"));
    }
    if (sv(req[http::field::content_type]).find("application/json") == std::string_view::npos) {
      return s->send(error_response(http::status::unsupported_media_type, req, "bad_request",
                                    "the body must be application/json"));
    }
  }
  if (post && path == "/login") return login(s, req);

  const std::string token = cookie_value(sv(req[http::field::cookie]), kCookieName);
  std::optional<Session> session = token.empty() ? std::nullopt : sessions.find(token, now_ms());
  if (!session) {
    return s->send(error_response(http::status::unauthorized, req, "unauthenticated",
                                  "log in first (POST /login)"));
  }
  if (post && !csrf_matches(*session, sv(req["X-CSRF-Token"]))) {
    log.event("warn", "csrf_refused",
              {{"user", session->user}, {"remote", s->remote()}, {"path", path}});
    return s->send(error_response(http::status::forbidden, req, "csrf",
                                  "missing or wrong X-CSRF-Token header"));
  }
  const json who = {{"user", session->user}, {"role", to_string(session->role)}};

  if (get && path == "/api/session") {
    json j = who;
    j["csrf"] = session->csrf;
    return s->send(json_response(http::status::ok, req, j));
  }
  if (get && path == "/api/cabin") {
    json v = full_view();
    v["you"] = who;
    return s->send(json_response(http::status::ok, req, v));
  }
  if (get && path == "/api/events") {
    streams.remove_if([](const auto& stream) { return stream->closed(); });
    if (streams.size() >= options.max_event_clients) {
      return s->send(
          error_response(http::status::service_unavailable, req, "busy", "too many live clients"));
    }
    const auto query = query_of(target);
    const std::string seat = query.contains("seat") ? query.at("seat") : "";
    if (!seat.empty() && !pki::is_valid_seat_id(seat)) {
      return s->send(
          error_response(http::status::bad_request, req, "bad_request", "seat: not a seat id"));
    }
    streams.push_back(s);
    std::string first = event_text("cabin", view);
    if (!seat.empty() && dds) {
      s->watch(seat);
      s->live_sent = dds->changes(seat);
      first += event_text("seat", live_of(seat));
    }
    s->start_stream(session->token, std::move(first));
    return;
  }
  if (get && path.starts_with("/api/seats/")) {
    const std::string seat = path.substr(std::string_view("/api/seats/").size());
    std::optional<json> detail = seat_detail(status, seat);
    if (!detail) {
      return s->send(error_response(http::status::not_found, req, "unknown_seat",
                                    "the hub reports no seat '" + seat + "'"));
    }
    if (dds) detail->update(dds->seat_json(seat, now_ms()));
    return s->send(json_response(http::status::ok, req, *detail));
  }
  if (get && path.starts_with("/api/maintenance/")) {
    return maintenance(s, req, path.substr(std::string_view("/api/maintenance/").size()));
  }
  if (post && path == "/logout") {
    sessions.remove(session->token);
    log.event("info", "logout", {{"user", session->user}, {"remote", s->remote()}});
    Response res = json_response(http::status::ok, req, {{"ok", true}});
    res.set(http::field::set_cookie,
            std::string(kCookieName) + "=; Path=/; Secure; HttpOnly; SameSite=Strict; Max-Age=0");
    return s->send(std::move(res));
  }
  if (post && path == "/api/phase") return action(s, req, *session, Action::kPhase, "");
  if (post && path == "/api/lockout") return action(s, req, *session, Action::kLockout, "");
  if (post && path.starts_with("/api/seats/")) {
    const std::string rest = path.substr(std::string_view("/api/seats/").size());
    const std::size_t slash = rest.find('/');
    const std::string seat = rest.substr(0, slash);
    const std::string verb = slash == std::string::npos ? "" : rest.substr(slash + 1);
    if (verb == "maintain") return action(s, req, *session, Action::kMaintain, seat);
    if (verb == "reset") return action(s, req, *session, Action::kReset, seat);
  }
  if (post && path.starts_with("/api/alarms/") && path.ends_with("/ack")) {
    const std::string id = path.substr(std::string_view("/api/alarms/").size(),
                                       path.size() - std::string_view("/api/alarms/").size() - 4);
    if (session->role < Role::kCrew) {
      return s->send(error_response(http::status::forbidden, req, "forbidden",
                                    "acknowledging an alarm needs the crew role"));
    }
    const AckResult r = alarms.acknowledge(id, session->user, now_ms());
    if (r == AckResult::kUnknown) {
      return s->send(error_response(http::status::not_found, req, "unknown_alarm", id));
    }
    log.event("info", "alarm_acknowledged", {{"user", session->user}, {"alarm", id}});
    view["alarms"] = alarms.to_json();
    view_text.clear();  // the next status goes out even if the hub's is unchanged
    broadcast(event_text("cabin", view));
    return s->send(json_response(http::status::ok, req,
                                 {{"ok", true}, {"already", r == AckResult::kAlready}}));
  }
  return s->send(error_response(http::status::not_found, req, "not_found", path));
}

void PanelServer::Impl::login(const std::shared_ptr<HttpSession>& s,
                              const http::request<http::string_body>& req) {
  const json body = json::parse(req.body(), nullptr, false);
  if (!body.is_object() || !body.contains("user") || !body["user"].is_string() ||
      !body.contains("password") || !body["password"].is_string()) {
    return s->send(error_response(http::status::bad_request, req, "bad_request",
                                  "expected {\"user\": ..., \"password\": ...}"));
  }
  const std::string user = body["user"].get<std::string>();
  const std::string ip_key = "ip:" + s->remote();
  const std::string user_key = "user:" + user.substr(0, 64);
  const std::int64_t now = now_ms();
  std::optional<std::int64_t> wait = limiter.blocked_for_ms(ip_key, now);
  if (!wait) wait = limiter.blocked_for_ms(user_key, now);
  if (wait || hashes_in_flight >= kMaxHashesInFlight) {
    const std::int64_t wait_s = wait ? (*wait + 999) / 1000 : 1;
    log.event("warn", "login_limited",
              {{"user", user.substr(0, 64)}, {"remote", s->remote()}, {"retry_after_s", wait_s}});
    Response res =
        error_response(http::status::too_many_requests, req, "rate_limited",
                       "too many failed logins; try again in " + std::to_string(wait_s) + " s");
    res.set(http::field::retry_after, std::to_string(wait_s));
    return s->send(std::move(res));
  }
  const Account* found = accounts.find(user);
  Account account = found != nullptr ? *found : dummy_account;
  ++hashes_in_flight;
  asio::post(work_pool, [self = this, s, req, account = std::move(account),
                         password = body["password"].get<std::string>(), known = found != nullptr,
                         user, ip_key, user_key] {
    const bool ok = verify_password(account, password) && known;
    asio::post(self->ioc, [self, s, req, ok, account, user, ip_key, user_key] {
      --self->hashes_in_flight;
      const std::int64_t done_ms = self->now_ms();
      if (!ok) {
        self->limiter.record_failure(ip_key, done_ms);
        self->limiter.record_failure(user_key, done_ms);
        self->log.event("warn", "login_failed",
                        {{"user", user.substr(0, 64)}, {"remote", s->remote()}});
        return s->send(error_response(http::status::unauthorized, req, "bad_login",
                                      "wrong user name or password"));
      }
      self->limiter.record_success(ip_key);
      self->limiter.record_success(user_key);
      const Session& session = self->sessions.create(account.user, account.role, done_ms);
      self->log.event(
          "info", "login",
          {{"user", account.user}, {"role", to_string(account.role)}, {"remote", s->remote()}});
      Response res = json_response(http::status::ok, req,
                                   {{"ok", true},
                                    {"user", account.user},
                                    {"role", to_string(account.role)},
                                    {"csrf", session.csrf}});
      res.set(http::field::set_cookie,
              std::string(kCookieName) + "=" + session.token +
                  "; Path=/; Secure; HttpOnly; SameSite=Strict; Max-Age=" +
                  std::to_string(self->options.session_limits.absolute_ms / 1000));
      s->send(std::move(res));
    });
  });
}

void PanelServer::Impl::action(const std::shared_ptr<HttpSession>& s,
                               const http::request<http::string_body>& req, const Session& session,
                               Action a, const std::string& seat) {
  json body = req.body().empty() ? json::object() : json::parse(req.body(), nullptr, false);
  auto made = control_request_for(a, body, seat, session.user, session.role,
                                  now_ms() + options.action_timeout_ms);
  if (const auto* refusal = std::get_if<ActionRefusal>(&made)) {
    log.event("warn", "action_refused",
              {{"user", session.user},
               {"cmd", to_string(a)},
               {"seat", seat},
               {"error", refusal->error},
               {"message", refusal->message}});
    return s->send(error_response(static_cast<http::status>(refusal->http_status), req,
                                  refusal->error, refusal->message));
  }
  const std::string line = std::get<json>(made).dump();
  asio::post(work_pool, [self = this, s, req, line, user = session.user, a, seat] {
    cabin_hub::ControlReply reply = cabin_hub::control_request(
        self->options.control_socket, line, static_cast<int>(self->options.action_timeout_ms));
    asio::post(self->ioc, [self, s, req, reply = std::move(reply), user, a, seat] {
      json fields = {{"user", user}, {"cmd", to_string(a)}};
      if (!seat.empty()) fields["seat"] = seat;
      if (reply.status != cabin_hub::ControlStatus::kOk) {
        fields["error"] = reply.error;
        self->log.event("error", "action_failed", fields);
        return s->send(error_response(http::status::service_unavailable, req, "hub_unreachable",
                                      "the hub did not answer: " + reply.error));
      }
      const json answer = json::parse(reply.line, nullptr, false);
      if (answer.is_discarded() || !answer.is_object()) {
        return s->send(error_response(http::status::bad_gateway, req, "internal",
                                      "the hub's answer is not JSON"));
      }
      fields["ok"] = answer.value("ok", false);
      if (!answer.value("ok", false)) fields["error"] = answer.value("error", std::string());
      self->log.event("info", "action", fields);
      self->ask_hub();  // the seat map shows the effect at once
      if (answer.value("ok", false)) return s->send(json_response(http::status::ok, req, answer));
      const int code = http_status_for_hub_error(answer.value("error", std::string()));
      s->send(json_response(static_cast<http::status>(code), req, answer));
    });
  });
}

void PanelServer::Impl::maintenance(const std::shared_ptr<HttpSession>& s,
                                    const http::request<http::string_body>& req,
                                    std::string_view what) {
  if (options.db.empty()) {
    return s->send(error_response(http::status::not_found, req, "no_database",
                                  "cabin-panel was started without --db"));
  }
  if (what != "history" && what != "due") {
    return s->send(error_response(http::status::not_found, req, "not_found", std::string(what)));
  }
  const auto query = query_of(sv(req.target()));
  asio::post(work_pool, [self = this, s, req, query, history = what == "history"] {
    MaintenanceQuery q = history ? maintenance_history(self->options.db, query, self->now_ms())
                                 : maintenance_due(self->options.db, query, self->now_ms());
    asio::post(self->ioc, [s, req, q = std::move(q)] {
      s->send(json_response(static_cast<http::status>(q.http_status), req, q.body));
    });
  });
}

PanelServer::PanelServer(PanelOptions options, PanelLog& log)
    : impl_(std::make_unique<Impl>(std::move(options), log)) {}

PanelServer::~PanelServer() {
  impl_->ioc.stop();
  impl_->poll_pool.join();
  impl_->work_pool.join();
}

std::uint16_t PanelServer::port() const { return impl_->acceptor.local_endpoint().port(); }

void PanelServer::run() {
  impl_->start();
  impl_->log.event("info", "ready",
                   {{"port", port()},
                    {"address", impl_->options.address},
                    {"control_socket", impl_->options.control_socket},
                    {"accounts", impl_->accounts.all().size()},
                    {"dds", !impl_->dds             ? "off"
                            : impl_->dds->secured() ? impl_->options.dds_security_dir
                                                    : "insecure"}});
  impl_->ioc.run();
  impl_->notify.stopping();
  json stopped = {{"events_sent", impl_->events_sent}, {"clients_dropped", impl_->clients_dropped}};
  if (impl_->dds) {
    const PanelDdsCounters c = impl_->dds->counters();
    stopped["dds_maps"] = c.maps;
    stopped["dds_statuses"] = c.statuses;
    stopped["dds_rejected"] = c.rejected;
    stopped["dds_cabin_changes"] = c.cabin_changes;
  }
  impl_->log.event("info", "stopped", stopped);
}

void PanelServer::stop() { impl_->ioc.stop(); }

}  // namespace cabin_panel
