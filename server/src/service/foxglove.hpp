// The Foxglove WebSocket protocol (ws-protocol spec v1, subprotocols foxglove.websocket.v1 and foxglove.sdk.v1)
// as pure functions and one per-client state, so that every rule is unit-tested without sockets
// (tests/server/test_foxglove.cpp); server.cpp only moves the bytes (docs/server.md "Foxglove WebSocket").
// The channels are telemetry/channels.hpp's; the services are the REST commands (Api::command).
#pragma once

#include <array>
#include <cstdint>
#include <map>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include <nlohmann/json.hpp>

#include "jetsim/telemetry/channels.hpp"

namespace jetsim::service::foxglove {

/// The subprotocols this server speaks, in order of preference.
inline constexpr std::array<std::string_view, 2> kSubprotocols = {"foxglove.websocket.v1", "foxglove.sdk.v1"};
/// The one of ours the client offered first in its Sec-WebSocket-Protocol header ("a, b"), "" when none.
std::string_view chooseSubprotocol(std::string_view offered);

/// Binary opcodes (spec "Binary messages"), integers little-endian.
inline constexpr std::uint8_t kOpMessageData = 0x01;  ///< server: sub id u32, timestamp u64 ns, payload
inline constexpr std::uint8_t kOpServiceCallResponse =
    0x03;  ///< server: service u32, call u32, enc len u32, enc, payload
inline constexpr std::uint8_t kOpClientMessageData = 0x01;  ///< client: channel u32, payload (not supported here)
inline constexpr std::uint8_t kOpServiceCallRequest =
    0x02;  ///< client: service u32, call u32, enc len u32, enc, payload

inline constexpr std::size_t kMessageDataHeaderBytes = 13;
/// The 13 bytes before a MessageData payload.
std::array<char, kMessageDataHeaderBytes> messageDataHeader(std::uint32_t subscription_id, std::uint64_t timestamp_ns);
/// A whole MessageData frame (header + payload).
std::string messageData(std::uint32_t subscription_id, std::uint64_t timestamp_ns, std::string_view payload);
std::string serviceCallResponse(std::uint32_t service_id, std::uint32_t call_id, std::string_view encoding,
                                std::string_view payload);

/// A MessageData frame read back (the tests' decoder); nullopt with `error` set when it is not one.
struct MessageDataFrame {
  std::uint32_t subscription_id = 0;
  std::uint64_t timestamp_ns = 0;
  std::string payload;
};
std::optional<MessageDataFrame> parseMessageData(std::string_view bytes, std::string* error);

/// A client's service call request (binary opcode 0x02).
struct ServiceCallRequest {
  std::uint32_t service_id = 0, call_id = 0;
  std::string encoding;
  std::string payload;
};
/// Parses a client binary message; nullopt with `error` naming what is wrong (truncated, unknown opcode, …).
std::optional<ServiceCallRequest> parseServiceCallRequest(std::string_view bytes, std::string* error);

/// One service: a REST command behind the same rules (docs/server.md "Foxglove WebSocket").
struct Service {
  std::uint32_t id = 0;
  std::string_view name;      ///< "/fault"
  std::string_view type;      ///< "jetsim.Fault"
  std::string_view resource;  ///< the REST resource: "faults", "trajectory", "sim"
  std::string_view request_schema, response_schema;
};
const std::vector<Service>& services();
const Service* findService(std::uint32_t id);

/// The server's JSON messages.
std::string serverInfo(std::string_view name, std::string_view session_id);
std::string advertise();          ///< every channel of telemetry::channelSpecs(), id = the Channel's value
std::string advertiseServices();  ///< every service
enum class Level { Info = 0, Warning = 1, Error = 2 };
std::string status(Level level, std::string_view message);
std::string serviceCallFailure(std::uint32_t service_id, std::uint32_t call_id, std::string_view message);

/// The timestamp of an event on /events: its t_s (simulation time) in ns, else `fallback_ns`.
std::uint64_t eventTimeNs(std::string_view event_json, std::uint64_t fallback_ns);

/// What one client message asks of the network layer.
struct Outgoing {
  bool binary = false;
  std::string data;
};
/// A service call to run through Api::command; its answer goes back with answerServiceCall.
struct ServiceCall {
  std::uint32_t service_id = 0, call_id = 0;
  std::string resource;  ///< REST resource
  nlohmann::json body;   ///< the REST body (the "token" key removed)
  std::string token;     ///< "" when the request carried none
  std::string encoding;  ///< echoed in the response
};

/// The answer to a service call from the REST command's status and JSON body: a serviceCallResponse (binary,
/// payload {"status", "result"}) when the status is below 300, else a serviceCallFailure naming the error.
Outgoing answerServiceCall(const ServiceCall& call, int status, std::string_view body);

/// One client's protocol state: its subscriptions. The network layer feeds it every message.
class ClientState {
 public:
  /// serverInfo, advertise, advertiseServices: what a new client gets first.
  static std::vector<Outgoing> hello(std::string_view server_name, std::string_view session_id);

  /// One client message: replies (status errors) go to `out`; a valid service call is returned to be run.
  std::optional<ServiceCall> handle(std::string_view data, bool binary, std::vector<Outgoing>& out);

  /// The client's subscription to a channel, nullopt when it has none.
  std::optional<std::uint32_t> subscription(telemetry::Channel channel) const;
  bool subscribedToFrames() const;  ///< any of /telemetry, /tf, /scene
  std::size_t subscriptionCount() const { return subscriptions_.size(); }

  static constexpr std::size_t kMaxSubscriptions = 64;

 private:
  void handleText(std::string_view text, std::vector<Outgoing>& out);
  std::map<std::uint32_t, telemetry::Channel> subscriptions_;  ///< subscription id → channel
};

}  // namespace jetsim::service::foxglove
