#include "foxglove.hpp"

#include <cstring>

#include "protocol.hpp"

namespace jetsim::service::foxglove {

namespace {

using nlohmann::json;
using telemetry::Channel;

void putU32(std::string& out, std::uint32_t v) {
  for (int i = 0; i < 4; ++i) out += static_cast<char>((v >> (8 * i)) & 0xff);
}

std::uint32_t getU32(std::string_view b, std::size_t at) {
  std::uint32_t v = 0;
  for (int i = 0; i < 4; ++i) v |= static_cast<std::uint32_t>(static_cast<unsigned char>(b[at + i])) << (8 * i);
  return v;
}

std::uint64_t getU64(std::string_view b, std::size_t at) {
  std::uint64_t v = 0;
  for (int i = 0; i < 8; ++i) v |= static_cast<std::uint64_t>(static_cast<unsigned char>(b[at + i])) << (8 * i);
  return v;
}

std::string text(const json& j) {
  return j.dump(-1, ' ', false, kReplaceInvalidUtf8);
}

/// A parse error without the bytes the parser last read: the client's input is never echoed back.
std::string withoutInput(const std::string& message) {
  const auto cut = message.find("; last read");
  return cut == std::string::npos ? message : message.substr(0, cut);
}

void setError(std::string* error, std::string message) {
  if (error) *error = std::move(message);
}

// The services' request schemas: the REST bodies (docs/server.md "Endpoints") plus an optional token.
constexpr std::string_view kFaultRequestSchema = R"json({"type":"object","title":"jetsim.FaultRequest",
"required":["jet","kind"],"properties":{
"jet":{"type":["string","integer"],"description":"jet name or 0-based index"},
"kind":{"type":"string","enum":["shutdown","partial","stuck","rpm_sensor","clear"]},
"fraction":{"type":"number","description":"kind partial: the share of thrust kept, in (0, 1)"},
"rpm_mode":{"type":"string","enum":["freeze","zero"],"description":"kind rpm_sensor"},
"at_s":{"type":"number","description":"absolute simulation time; absent = now"},
"token":{"type":"string","description":"the server's token when it has one"}}})json";
constexpr std::string_view kTrajectoryRequestSchema = R"json({"type":"object","title":"jetsim.TrajectoryRequest",
"properties":{
"maneuver":{"type":"string","enum":["hover","up","down","forward","backward","left","right","yaw_left","yaw_right","takeoff","land"]},
"duration_s":{"type":"number"},
"waypoints":{"type":"array","items":{"type":"object","required":["t_s","com_m"],"properties":{
"t_s":{"type":"number"},"com_m":{"type":"array","items":{"type":"number"},"minItems":3,"maxItems":3},
"yaw_deg":{"type":"number"}}}},
"token":{"type":"string"}}})json";
constexpr std::string_view kSimRequestSchema = R"json({"type":"object","title":"jetsim.SimRequest","properties":{
"action":{"type":"string","enum":["pause","resume","step","reset"]},"steps":{"type":"integer","minimum":1},
"speed":{"type":["number","string"],"description":"0.01 to 1000, or \"max\""},"token":{"type":"string"}}})json";
constexpr std::string_view kResponseSchema = R"json({"type":"object","title":"jetsim.CommandResponse",
"required":["status","result"],"properties":{"status":{"type":"integer","description":"the REST status code"},
"result":{"type":"object","description":"the REST answer's body"}}})json";

}  // namespace

std::string_view chooseSubprotocol(std::string_view offered) {
  std::size_t start = 0;
  while (start < offered.size()) {
    std::size_t end = offered.find(',', start);
    if (end == std::string_view::npos) end = offered.size();
    std::string_view item = offered.substr(start, end - start);
    while (!item.empty() && (item.front() == ' ' || item.front() == '\t')) item.remove_prefix(1);
    while (!item.empty() && (item.back() == ' ' || item.back() == '\t')) item.remove_suffix(1);
    for (std::string_view ours : kSubprotocols)
      if (item == ours) return ours;
    start = end + 1;
  }
  return {};
}

std::array<char, kMessageDataHeaderBytes> messageDataHeader(std::uint32_t subscription_id, std::uint64_t ts) {
  std::array<char, kMessageDataHeaderBytes> h{};
  h[0] = static_cast<char>(kOpMessageData);
  for (int i = 0; i < 4; ++i) h[1 + i] = static_cast<char>((subscription_id >> (8 * i)) & 0xff);
  for (int i = 0; i < 8; ++i) h[5 + i] = static_cast<char>((ts >> (8 * i)) & 0xff);
  return h;
}

std::string messageData(std::uint32_t subscription_id, std::uint64_t timestamp_ns, std::string_view payload) {
  const auto h = messageDataHeader(subscription_id, timestamp_ns);
  std::string out(h.data(), h.size());
  out.append(payload.data(), payload.size());
  return out;
}

std::string serviceCallResponse(std::uint32_t service_id, std::uint32_t call_id, std::string_view encoding,
                                std::string_view payload) {
  std::string out(1, static_cast<char>(kOpServiceCallResponse));
  putU32(out, service_id);
  putU32(out, call_id);
  putU32(out, static_cast<std::uint32_t>(encoding.size()));
  out.append(encoding.data(), encoding.size());
  out.append(payload.data(), payload.size());
  return out;
}

std::optional<MessageDataFrame> parseMessageData(std::string_view b, std::string* error) {
  if (b.empty()) return setError(error, "empty binary message"), std::nullopt;
  if (static_cast<std::uint8_t>(b[0]) != kOpMessageData)
    return setError(error, "binary opcode " + std::to_string(static_cast<unsigned char>(b[0])) + " is not MessageData"),
           std::nullopt;
  if (b.size() < kMessageDataHeaderBytes)
    return setError(error, "MessageData truncated: " + std::to_string(b.size()) + " bytes, the header needs 13"),
           std::nullopt;
  return MessageDataFrame{getU32(b, 1), getU64(b, 5), std::string(b.substr(kMessageDataHeaderBytes))};
}

std::optional<ServiceCallRequest> parseServiceCallRequest(std::string_view b, std::string* error) {
  if (b.empty()) return setError(error, "empty binary message"), std::nullopt;
  const auto op = static_cast<std::uint8_t>(b[0]);
  if (op == kOpClientMessageData)
    return setError(error, "client message data (opcode 0x01) is not supported: this server has no clientPublish"),
           std::nullopt;
  if (op != kOpServiceCallRequest)
    return setError(error, "unknown binary opcode " + std::to_string(op) + " (expected 2, a service call request)"),
           std::nullopt;
  if (b.size() < 13)
    return setError(error, "service call request truncated: " + std::to_string(b.size()) +
                               " bytes, the header (opcode, service id, call id, encoding length) needs 13"),
           std::nullopt;
  ServiceCallRequest r;
  r.service_id = getU32(b, 1);
  r.call_id = getU32(b, 5);
  const std::uint32_t encoding_length = getU32(b, 9);
  if (encoding_length > b.size() - 13)
    return setError(error, "service call request truncated: the encoding length " + std::to_string(encoding_length) +
                               " exceeds the " + std::to_string(b.size() - 13) + " bytes left"),
           std::nullopt;
  r.encoding = std::string(b.substr(13, encoding_length));
  r.payload = std::string(b.substr(13 + encoding_length));
  return r;
}

const std::vector<Service>& services() {
  static const std::vector<Service> list = {
      {1, "/fault", "jetsim.Fault", "faults", kFaultRequestSchema, kResponseSchema},
      {2, "/trajectory", "jetsim.Trajectory", "trajectory", kTrajectoryRequestSchema, kResponseSchema},
      {3, "/sim", "jetsim.Sim", "sim", kSimRequestSchema, kResponseSchema},
  };
  return list;
}

const Service* findService(std::uint32_t id) {
  for (const Service& s : services())
    if (s.id == id) return &s;
  return nullptr;
}

std::string serverInfo(std::string_view name, std::string_view session_id) {
  return text({{"op", "serverInfo"},
               {"name", name},
               {"capabilities", json::array({"services"})},
               {"supportedEncodings", json::array({"json"})},
               {"metadata", {{"timestamps", "simulation time"}}},
               {"sessionId", session_id}});
}

std::string advertise() {
  json channels = json::array();
  for (const telemetry::ChannelSpec& c : telemetry::channelSpecs())
    channels.push_back({{"id", static_cast<int>(c.channel)},
                        {"topic", c.topic},
                        {"encoding", c.encoding},
                        {"schemaName", c.schema_name},
                        {"schema", c.schema},
                        {"schemaEncoding", c.schema_encoding}});
  return text({{"op", "advertise"}, {"channels", channels}});
}

std::string advertiseServices() {
  json list = json::array();
  for (const Service& s : services()) {
    auto definition = [&](std::string_view schema, const char* suffix) {
      return json{{"encoding", "json"},
                  {"schemaName", std::string(s.type) + suffix},
                  {"schemaEncoding", "jsonschema"},
                  {"schema", schema}};
    };
    // request/response for current clients, requestSchema/responseSchema for older ones (the spec's first form)
    list.push_back({{"id", s.id},
                    {"name", s.name},
                    {"type", s.type},
                    {"request", definition(s.request_schema, "_Request")},
                    {"response", definition(s.response_schema, "_Response")},
                    {"requestSchema", s.request_schema},
                    {"responseSchema", s.response_schema}});
  }
  return text({{"op", "advertiseServices"}, {"services", list}});
}

std::string status(Level level, std::string_view message) {
  return text({{"op", "status"}, {"level", static_cast<int>(level)}, {"message", message}});
}

std::string serviceCallFailure(std::uint32_t service_id, std::uint32_t call_id, std::string_view message) {
  return text({{"op", "serviceCallFailure"}, {"serviceId", service_id}, {"callId", call_id}, {"message", message}});
}

std::uint64_t eventTimeNs(std::string_view event_json, std::uint64_t fallback_ns) {
  const json e = json::parse(event_json.begin(), event_json.end(), nullptr, false);
  if (e.is_object() && e.contains("t_s") && e["t_s"].is_number()) return telemetry::simTimeNs(e["t_s"].get<double>());
  return fallback_ns;
}

Outgoing answerServiceCall(const ServiceCall& call, int status_code, std::string_view body) {
  json result = json::parse(body.begin(), body.end(), nullptr, false);
  if (status_code < 300) {
    if (result.is_discarded()) result = json::object();
    return {true, serviceCallResponse(call.service_id, call.call_id, call.encoding,
                                      text({{"status", status_code}, {"result", result}}))};
  }
  std::string message = "HTTP " + std::to_string(status_code);
  if (result.is_object() && result.contains("error") && result["error"].is_object()) {
    const json& e = result["error"];
    if (e.contains("code") && e["code"].is_string()) message += " " + e["code"].get<std::string>();
    if (e.contains("message") && e["message"].is_string()) message += ": " + e["message"].get<std::string>();
    if (e.contains("field") && e["field"].is_string() && !e["field"].get<std::string>().empty())
      message += " (field '" + e["field"].get<std::string>() + "')";
  }
  return {false, serviceCallFailure(call.service_id, call.call_id, message)};
}

// ---- ClientState --------------------------------------------------------------------------------------

std::vector<Outgoing> ClientState::hello(std::string_view server_name, std::string_view session_id) {
  return {{false, serverInfo(server_name, session_id)}, {false, advertise()}, {false, advertiseServices()}};
}

std::optional<std::uint32_t> ClientState::subscription(Channel channel) const {
  for (const auto& [id, c] : subscriptions_)
    if (c == channel) return id;
  return std::nullopt;
}

bool ClientState::subscribedToFrames() const {
  for (const auto& [id, c] : subscriptions_)
    if (c != Channel::Events) return true;
  return false;
}

std::optional<ServiceCall> ClientState::handle(std::string_view data, bool binary, std::vector<Outgoing>& out) {
  if (!binary) {
    handleText(data, out);
    return std::nullopt;
  }
  std::string error;
  std::optional<ServiceCallRequest> request = parseServiceCallRequest(data, &error);
  if (!request) {
    out.push_back({false, status(Level::Error, error)});
    return std::nullopt;
  }
  const Service* service = findService(request->service_id);
  if (!service) {
    out.push_back({false, serviceCallFailure(request->service_id, request->call_id,
                                             "unknown service id " + std::to_string(request->service_id) +
                                                 " (see advertiseServices)")});
    return std::nullopt;
  }
  if (request->encoding != "json") {
    out.push_back({false, serviceCallFailure(
                              request->service_id, request->call_id,
                              "service " + std::string(service->name) + ": unsupported encoding (supported: json)")});
    return std::nullopt;
  }
  Parsed<json> body = parseJsonObject(request->payload);
  if (!ok(body)) {
    const ApiError& e = std::get<ApiError>(body);
    out.push_back({false, serviceCallFailure(request->service_id, request->call_id,
                                             "service " + std::string(service->name) + ": " + e.code + ": " +
                                                 withoutInput(e.message))});
    return std::nullopt;
  }
  ServiceCall call;
  call.service_id = request->service_id;
  call.call_id = request->call_id;
  call.resource = std::string(service->resource);
  call.encoding = request->encoding;
  call.body = std::move(std::get<json>(body));
  if (call.body.contains("token")) {
    if (!call.body["token"].is_string()) {
      out.push_back(
          {false, serviceCallFailure(call.service_id, call.call_id,
                                     "service " + std::string(service->name) + ": 'token' must be a string")});
      return std::nullopt;
    }
    call.token = call.body["token"].get<std::string>();
    call.body.erase("token");
  }
  return call;
}

void ClientState::handleText(std::string_view data, std::vector<Outgoing>& out) {
  auto fail = [&](const std::string& message) { out.push_back({false, status(Level::Error, message)}); };
  Parsed<json> parsed = parseJsonObject(data);
  if (!ok(parsed)) {
    const ApiError& e = std::get<ApiError>(parsed);
    return fail("text message: " + e.code + ": " + withoutInput(e.message));
  }
  const json& m = std::get<json>(parsed);
  if (!m.contains("op") || !m["op"].is_string()) return fail("text message: 'op' is missing or not a string");
  const std::string op = m["op"].get<std::string>();
  auto uint32At = [](const json& v, std::uint32_t& out_value) {
    if (!v.is_number_integer() && !v.is_number_unsigned()) return false;
    if (v.is_number_unsigned()) {
      const auto u = v.get<std::uint64_t>();
      if (u > 0xffffffffull) return false;
      out_value = static_cast<std::uint32_t>(u);
      return true;
    }
    const auto i = v.get<std::int64_t>();
    if (i < 0 || i > 0xffffffffll) return false;
    out_value = static_cast<std::uint32_t>(i);
    return true;
  };
  if (op == "subscribe") {
    if (!m.contains("subscriptions") || !m["subscriptions"].is_array())
      return fail("subscribe: 'subscriptions' must be an array");
    const json& list = m["subscriptions"];
    for (std::size_t i = 0; i < list.size(); ++i) {
      const std::string where = "subscribe: subscriptions[" + std::to_string(i) + "]";
      const json& s = list[i];
      std::uint32_t id = 0, channel = 0;
      if (!s.is_object() || !s.contains("id") || !uint32At(s["id"], id))
        fail(where + ".id must be an unsigned 32-bit integer");
      else if (!s.contains("channelId") || !uint32At(s["channelId"], channel))
        fail(where + ".channelId must be an unsigned 32-bit integer");
      else if (channel >= telemetry::kChannelCount)
        fail(where + ": unknown channel id " + std::to_string(channel) + " (see advertise)");
      else if (subscriptions_.count(id))
        fail(where + ": subscription id " + std::to_string(id) + " is already in use");
      else if (subscription(static_cast<Channel>(channel)))
        fail(where + ": already subscribed to channel " + std::to_string(channel));
      else if (subscriptions_.size() >= kMaxSubscriptions)
        fail(where + ": at most " + std::to_string(kMaxSubscriptions) + " subscriptions");
      else
        subscriptions_.emplace(id, static_cast<Channel>(channel));
    }
    return;
  }
  if (op == "unsubscribe") {
    if (!m.contains("subscriptionIds") || !m["subscriptionIds"].is_array())
      return fail("unsubscribe: 'subscriptionIds' must be an array");
    const json& list = m["subscriptionIds"];
    for (std::size_t i = 0; i < list.size(); ++i) {
      std::uint32_t id = 0;
      const std::string where = "unsubscribe: subscriptionIds[" + std::to_string(i) + "]";
      if (!uint32At(list[i], id))
        fail(where + " must be an unsigned 32-bit integer");
      else if (subscriptions_.erase(id) == 0)
        fail(where + ": no subscription with id " + std::to_string(id));
    }
    return;
  }
  static constexpr std::string_view kKnownUnsupported[] = {"advertise",
                                                           "unadvertise",
                                                           "getParameters",
                                                           "setParameters",
                                                           "subscribeParameterUpdates",
                                                           "unsubscribeParameterUpdates",
                                                           "subscribeConnectionGraph",
                                                           "unsubscribeConnectionGraph",
                                                           "fetchAsset"};
  for (std::string_view known : kKnownUnsupported)
    if (op == known) return fail("op '" + op + "' is not supported by this server (capabilities: services)");
  fail("unknown op (expected subscribe or unsubscribe)");
}

}  // namespace jetsim::service::foxglove
