#include "access.hpp"

#include <arpa/inet.h>

#include <algorithm>
#include <cstring>

#include "jetsim/common/error.hpp"

namespace jetsim::service {

namespace {

std::string lower(std::string_view s) {
  std::string out(s);
  for (char& c : out)
    if (c >= 'A' && c <= 'Z') c = static_cast<char>(c - 'A' + 'a');
  return out;
}

bool hostNameChar(char c) {
  return (c >= 'a' && c <= 'z') || (c >= '0' && c <= '9') || c == '-' || c == '.' || c == '_';
}

/// An authority "host[:port]" or "[v6][:port]": the canonical host and the port text ("" when none).
std::optional<std::pair<std::string, std::string>> splitAuthority(std::string_view authority) {
  if (authority.empty()) return std::nullopt;
  std::string host;
  std::string_view rest;
  if (authority.front() == '[') {
    const std::size_t close = authority.find(']');
    if (close == std::string_view::npos) return std::nullopt;
    const std::string inner = lower(authority.substr(1, close - 1));
    in6_addr a6{};
    if (inner.empty() || inner.size() > 45 || inet_pton(AF_INET6, inner.c_str(), &a6) != 1) return std::nullopt;
    host = "[" + inner + "]";
    rest = authority.substr(close + 1);
  } else {
    const std::size_t colon = authority.find(':');
    host = lower(authority.substr(0, colon));
    rest = colon == std::string_view::npos ? std::string_view() : authority.substr(colon);
    if (!host.empty() && host.back() == '.') host.pop_back();  // the fully qualified form names the same host
    if (host.empty() || host.size() > 253 || !std::all_of(host.begin(), host.end(), hostNameChar))
      return std::nullopt;
  }
  std::string port;
  if (!rest.empty()) {
    if (rest.front() != ':' || rest.size() < 2 || rest.size() > 6) return std::nullopt;
    port = std::string(rest.substr(1));
    if (!std::all_of(port.begin(), port.end(), [](char c) { return c >= '0' && c <= '9'; })) return std::nullopt;
    const long value = std::stol(port);
    if (value < 1 || value > 65535) return std::nullopt;
    port = std::to_string(value);  // no leading zeros
  }
  return std::make_pair(host, port);
}

std::string bracketed(const std::string& address) {
  return address.find(':') != std::string::npos && address.front() != '[' ? "[" + address + "]" : address;
}

bool contains(const std::vector<std::string>& list, const std::string& value) {
  return std::find(list.begin(), list.end(), value) != list.end();
}

}  // namespace

std::optional<std::string> normalizeOrigin(std::string_view origin) {
  for (char c : origin)
    if (static_cast<unsigned char>(c) <= 0x20 || static_cast<unsigned char>(c) >= 0x7f) return std::nullopt;
  const std::size_t sep = origin.find("://");
  if (sep == std::string_view::npos) return std::nullopt;
  const std::string scheme = lower(origin.substr(0, sep));
  if (scheme != "http" && scheme != "https") return std::nullopt;
  std::string_view authority = origin.substr(sep + 3);
  if (!authority.empty() && authority.back() == '/') authority.remove_suffix(1);  // "http://host:port/" as typed
  if (authority.find_first_of("/?#@\\") != std::string_view::npos) return std::nullopt;
  const auto parts = splitAuthority(authority);
  if (!parts) return std::nullopt;
  std::string port = parts->second;
  if ((scheme == "http" && port == "80") || (scheme == "https" && port == "443")) port.clear();
  return scheme + "://" + parts->first + (port.empty() ? "" : ":" + port);
}

std::optional<std::string> hostOfHostHeader(std::string_view host_header) {
  for (char c : host_header)
    if (static_cast<unsigned char>(c) <= 0x20 || static_cast<unsigned char>(c) >= 0x7f) return std::nullopt;
  if (host_header.find_first_of("/?#@\\") != std::string_view::npos) return std::nullopt;
  const auto parts = splitAuthority(host_header);
  if (!parts) return std::nullopt;
  return parts->first;
}

bool isLoopbackHost(const std::string& host) {
  if (host == "localhost") return true;
  if (host.size() > 2 && host.front() == '[' && host.back() == ']') {
    const std::string inner = host.substr(1, host.size() - 2);
    in6_addr a6{};
    if (inet_pton(AF_INET6, inner.c_str(), &a6) != 1) return false;
    static const in6_addr loopback = IN6ADDR_LOOPBACK_INIT;
    if (std::memcmp(&a6, &loopback, sizeof a6) == 0) return true;
    // ::ffff:127.x.y.z, an IPv4 loopback address in IPv6 form
    static const unsigned char mapped[12] = {0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0xff, 0xff};
    return std::memcmp(a6.s6_addr, mapped, sizeof mapped) == 0 && a6.s6_addr[12] == 127;
  }
  in_addr a4{};
  return inet_pton(AF_INET, host.c_str(), &a4) == 1 && (ntohl(a4.s_addr) >> 24) == 127;
}

void validateAccessSettings(const AccessSettings& settings) {
  for (const std::string& o : settings.allow_origins) {
    if (o == "*" || o.find('*') != std::string::npos)
      throwInputError("jetsim serve: --allow-origin " + o,
                      "wildcards are refused: they would let every web page command the simulator; name each origin");
    if (lower(o) == "null")
      throwInputError("jetsim serve: --allow-origin null",
                      "refused: sandboxed frames and local files all send 'null', so it names no one page");
    if (!normalizeOrigin(o))
      throwInputError("jetsim serve: --allow-origin " + o,
                      "expected an origin: http:// or https://, a host and an optional port, no path");
  }
  for (const std::string& h : settings.allow_hosts) {
    const auto parts = splitAuthority(h);
    if (h.find('*') != std::string::npos || !parts || !parts->second.empty())
      throwInputError("jetsim serve: --allow-host " + h, "expected a host name or address without a port");
  }
}

AccessPolicy::AccessPolicy(const std::string& bind, unsigned short port, const AccessSettings& settings) {
  const std::string p = std::to_string(port);
  const std::string bind_host = bind == "localhost" ? "localhost" : lower(bracketed(bind));
  wildcard_bind_ = bind == "0.0.0.0" || bind == "::" || bind == "[::]";
  loopback_bind_ = isLoopbackHost(bind_host);
  for (const char* own : {"127.0.0.1", "localhost", "[::1]"}) origins_.push_back("http://" + std::string(own) + ":" + p);
  if (!wildcard_bind_) {
    if (const auto own = normalizeOrigin("http://" + bind_host + ":" + p); own && !contains(origins_, *own))
      origins_.push_back(*own);
  }
  for (const std::string& o : settings.allow_origins) {
    const auto canonical = normalizeOrigin(o);
    if (!canonical) continue;  // validateAccessSettings refused it already
    if (!contains(origins_, *canonical)) origins_.push_back(*canonical);
  }
  for (const std::string& h : settings.allow_hosts)
    if (const auto parts = splitAuthority(h)) hosts_.push_back(parts->first);
}

bool AccessPolicy::hostAllowed(std::string_view host_header, bool present, unsigned http_version) const {
  if (!loopback_bind_) return true;
  if (!present) return http_version < 11;  // HTTP/1.1 requires Host; HTTP/1.0 clients may leave it out
  const auto host = hostOfHostHeader(host_header);
  return host && (isLoopbackHost(*host) || contains(hosts_, *host));
}

bool AccessPolicy::originAllowed(std::string_view origin, bool present, std::string_view host_header) const {
  if (!present) return true;
  const auto canonical = normalizeOrigin(origin);
  if (!canonical) return false;  // "null" (sandboxed frames, files) and anything malformed
  if (contains(origins_, *canonical)) return true;
  if (wildcard_bind_ && !host_header.empty()) {
    const auto same = normalizeOrigin("http://" + std::string(host_header));
    return same && *same == *canonical;
  }
  return false;
}

std::vector<std::pair<std::string, std::string>> AccessPolicy::corsHeaders(std::string_view origin) const {
  const auto canonical = normalizeOrigin(origin);
  if (!canonical || !contains(origins_, *canonical)) return {};
  return {{"Access-Control-Allow-Origin", std::string(origin)}, {"Vary", "Origin"}};
}

}  // namespace jetsim::service
