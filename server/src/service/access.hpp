// Who may talk to the service (docs/server.md "Security"): the Origin allow-list against cross-site requests
// and WebSocket hijacking, the Host allow-list against DNS rebinding, and the CORS answers for allowed foreign
// origins. Pure functions over header values, unit-tested without sockets (tests/server/test_access.cpp).
#pragma once

#include <optional>
#include <string>
#include <string_view>
#include <utility>
#include <vector>

namespace jetsim::service {

/// "scheme://host[:port]" in canonical form: scheme and host lower-case, one trailing dot of the host dropped,
/// the scheme's default port (80, 443) dropped, IPv6 hosts in brackets. nullopt for anything else ("null", a
/// path, user info, a bad port, "*").
std::optional<std::string> normalizeOrigin(std::string_view origin);

/// The host of a Host header ("name", "name:port", "[v6]:port"), lower-case, one trailing dot dropped, brackets
/// kept for IPv6; nullopt when malformed (bad port, empty, spaces).
std::optional<std::string> hostOfHostHeader(std::string_view host_header);

/// True for "localhost", 127.0.0.0/8 in dotted-quad form and [::1] (as hostOfHostHeader returns them).
bool isLoopbackHost(const std::string& host);

struct AccessSettings {
  std::vector<std::string> allow_origins;  ///< --allow-origin URL (checked by normalizeOrigin; "*" refused)
  std::vector<std::string> allow_hosts;    ///< --allow-host NAME (e.g. a reverse proxy's name)
};

/// Throws InputError naming the flag when an --allow-origin or --allow-host value is not usable.
void validateAccessSettings(const AccessSettings& settings);

class AccessPolicy {
 public:
  /// `bind`: the listening address; `port`: the bound port (after binding, so that port 0 is resolved).
  AccessPolicy(const std::string& bind, unsigned short port, const AccessSettings& settings);

  /// A request's Host header may be served: always when bound off loopback (the token guards commands
  /// there); on loopback only loopback names and addresses, with or without a port, and --allow-host names.
  /// `present` is false when the request had no Host header (only HTTP/1.0 may omit it).
  bool hostAllowed(std::string_view host_header, bool present, unsigned http_version) const;

  /// A request's Origin header may be served: no header (not a browser) or an allowed origin. On a wildcard
  /// bind (0.0.0.0, ::) the request's own origin (http:// + its Host) is allowed too.
  bool originAllowed(std::string_view origin, bool present, std::string_view host_header) const;

  /// The CORS headers of an answer to a request from an allowed origin (another page of this service's, or an
  /// --allow-origin one); none for any other.
  std::vector<std::pair<std::string, std::string>> corsHeaders(std::string_view origin) const;

  /// The service's own origins and the --allow-origin ones, canonical (for messages and tests).
  const std::vector<std::string>& allowedOrigins() const { return origins_; }

 private:
  std::vector<std::string> origins_;  ///< own + allowed, canonical
  std::vector<std::string> hosts_;    ///< --allow-host, canonical
  bool loopback_bind_ = true, wildcard_bind_ = false;
};

}  // namespace jetsim::service
