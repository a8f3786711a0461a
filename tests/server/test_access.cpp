// The Origin and Host rules as pure functions (server/src/service/access.hpp): canonical forms, loopback names,
// the allow-lists and the CORS headers, without sockets.
#include <gtest/gtest.h>

#include "jetsim/common/error.hpp"
#include "service/access.hpp"

using namespace jetsim;
using namespace jetsim::service;

TEST(Access, OriginsHaveOneCanonicalForm) {
  EXPECT_EQ(normalizeOrigin("http://127.0.0.1:8080"), "http://127.0.0.1:8080");
  EXPECT_EQ(normalizeOrigin("HTTP://LocalHost:8080"), "http://localhost:8080");
  EXPECT_EQ(normalizeOrigin("http://localhost.:8080"), "http://localhost:8080");  // trailing dot
  EXPECT_EQ(normalizeOrigin("http://[::1]:8080"), "http://[::1]:8080");
  EXPECT_EQ(normalizeOrigin("http://[0:0:0:0:0:0:0:1]:8080"), "http://[0:0:0:0:0:0:0:1]:8080");
  EXPECT_EQ(normalizeOrigin("http://example.org:80"), "http://example.org");  // default ports dropped
  EXPECT_EQ(normalizeOrigin("https://example.org:443"), "https://example.org");
  EXPECT_EQ(normalizeOrigin("https://example.org:0443"), "https://example.org");
  EXPECT_EQ(normalizeOrigin("http://example.org:8080/"), "http://example.org:8080");  // as typed on a command line
  for (const char* bad : {"null", "", "*", "http://", "http://:80", "ftp://example.org", "file:///etc/passwd",
                          "http://example.org/path", "http://user@example.org", "http://example.org:99999",
                          "http://example.org:0", "http://example.org:x", "http://exa mple.org", "http://[::1",
                          "http://[zz::1]:80", "http://example.org\r\nX-Evil: 1", "http://a:1:2"})
    EXPECT_FALSE(normalizeOrigin(bad)) << bad;
}

TEST(Access, HostHeadersAndLoopbackNames) {
  EXPECT_EQ(hostOfHostHeader("127.0.0.1:8080"), "127.0.0.1");
  EXPECT_EQ(hostOfHostHeader("LOCALHOST"), "localhost");
  EXPECT_EQ(hostOfHostHeader("localhost.:8080"), "localhost");
  EXPECT_EQ(hostOfHostHeader("[::1]:8080"), "[::1]");
  EXPECT_EQ(hostOfHostHeader("Evil.Example."), "evil.example");
  for (const char* bad : {"", ":8080", "evil.example:", "evil.example:abc", "a b", "[::1", "x/y", "a@b"})
    EXPECT_FALSE(hostOfHostHeader(bad)) << bad;
  for (const char* loop : {"localhost", "127.0.0.1", "127.1.2.3", "[::1]", "[0:0:0:0:0:0:0:1]", "[::ffff:127.0.0.1]"})
    EXPECT_TRUE(isLoopbackHost(loop)) << loop;
  for (const char* other : {"evil.example", "localhost.evil.example", "127.0.0.1.evil.example", "128.0.0.1",
                            "0.0.0.0", "[::]", "[::2]", "192.168.1.10", "127.1", "2130706433", "evil-localhost"})
    EXPECT_FALSE(isLoopbackHost(other)) << other;
}

TEST(Access, LoopbackBindServesOnlyLoopbackHostsAndOwnOrigins) {
  AccessSettings settings;
  settings.allow_hosts = {"Proxy.Lab.Example."};
  settings.allow_origins = {"http://localhost:5173"};
  const AccessPolicy policy("127.0.0.1", 8080, settings);
  for (const char* host : {"127.0.0.1:8080", "127.0.0.1", "localhost:8080", "LOCALHOST:8080", "localhost.:8080",
                           "[::1]:8080", "proxy.lab.example", "PROXY.lab.example.:443"})
    EXPECT_TRUE(policy.hostAllowed(host, true, 11)) << host;
  for (const char* host : {"evil.example:8080", "evil.example", "localhost.evil.example:8080", "",
                           "127.0.0.1:99999", "lab.example"})
    EXPECT_FALSE(policy.hostAllowed(host, true, 11)) << host;
  EXPECT_FALSE(policy.hostAllowed("", false, 11));  // HTTP/1.1 requires a Host header
  EXPECT_TRUE(policy.hostAllowed("", false, 10));

  EXPECT_TRUE(policy.originAllowed("", false, "127.0.0.1:8080"));  // not a browser
  for (const char* origin : {"http://127.0.0.1:8080", "http://localhost:8080", "http://LocalHost.:8080",
                             "http://[::1]:8080", "http://localhost:5173"})
    EXPECT_TRUE(policy.originAllowed(origin, true, "127.0.0.1:8080")) << origin;
  for (const char* origin : {"http://evil.example", "http://127.0.0.1:8081", "https://127.0.0.1:8080", "null",
                             "http://localhost:5174", ""})
    EXPECT_FALSE(policy.originAllowed(origin, true, "127.0.0.1:8080")) << origin;
  // only a bind to every address takes the request's own Host as its origin
  EXPECT_FALSE(policy.originAllowed("http://evil.example:8080", true, "evil.example:8080"));
}

TEST(Access, CorsHeadersOnlyForAllowedOrigins) {
  AccessSettings settings;
  settings.allow_origins = {"http://localhost:5173"};
  const AccessPolicy policy("127.0.0.1", 8080, settings);
  const auto allowed = policy.corsHeaders("http://localhost:5173");
  ASSERT_EQ(allowed.size(), 2u);
  EXPECT_EQ(allowed[0].first, "Access-Control-Allow-Origin");
  EXPECT_EQ(allowed[0].second, "http://localhost:5173");
  EXPECT_EQ(allowed[1].first, "Vary");
  EXPECT_TRUE(policy.corsHeaders("http://evil.example").empty());
  EXPECT_TRUE(policy.corsHeaders("null").empty());
  EXPECT_TRUE(policy.corsHeaders("*").empty());
}

TEST(Access, OffLoopbackBindsLeaveHostsToTheToken) {
  const AccessPolicy bound("192.168.1.10", 9000, {});
  EXPECT_TRUE(bound.hostAllowed("jetsim.lab.example", true, 11));
  EXPECT_TRUE(bound.originAllowed("http://192.168.1.10:9000", true, "192.168.1.10:9000"));
  EXPECT_FALSE(bound.originAllowed("http://evil.example", true, "192.168.1.10:9000"));
  const AccessPolicy every("0.0.0.0", 9000, {});
  EXPECT_TRUE(every.originAllowed("http://jetsim.lab.example:9000", true, "jetsim.lab.example:9000"));
  EXPECT_FALSE(every.originAllowed("http://evil.example:9000", true, "jetsim.lab.example:9000"));
  const AccessPolicy v6("::1", 9000, {});
  EXPECT_FALSE(v6.hostAllowed("evil.example", true, 11));
  EXPECT_TRUE(v6.originAllowed("http://[::1]:9000", true, "[::1]:9000"));
}

TEST(Access, BadAllowListsAreNamedErrors) {
  auto message = [](AccessSettings s) {
    try {
      validateAccessSettings(s);
    } catch (const InputError& e) {
      return std::string(e.what());
    }
    return std::string();
  };
  EXPECT_NE(message({{"*"}, {}}).find("--allow-origin *"), std::string::npos);
  EXPECT_NE(message({{"http://*.example"}, {}}).find("wildcards"), std::string::npos);
  EXPECT_NE(message({{"null"}, {}}).find("--allow-origin null"), std::string::npos);
  EXPECT_NE(message({{"example.org"}, {}}).find("expected an origin"), std::string::npos);
  EXPECT_NE(message({{}, {"proxy:8080"}}).find("--allow-host proxy:8080"), std::string::npos);
  EXPECT_NE(message({{}, {"*"}}).find("--allow-host"), std::string::npos);
  EXPECT_EQ(message({{"https://lab.example", "http://localhost:3000/"}, {"proxy.lab.example", "[::1]"}}), "");
}
