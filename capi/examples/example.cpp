// The C++ wrapper (translucent.hpp) end to end, built and run by .ci/run:
//
//   example-cpp SCENE.blob
//
// prints the same lines as the C example (and examples/reference.rs) for the same queries, so
// the outputs can be compared byte for byte, and checks that errors arrive as exceptions with
// their status codes. Exit status 0 when every check passed.
#include "translucent.hpp"

#include <cmath>
#include <cstdio>
#include <cstring>
#include <fstream>
#include <iterator>
#include <vector>

namespace {

int failures = 0;

void check(bool ok, const char* what) {
  if (!ok) {
    std::fprintf(stderr, "FAILED: %s\n", what);
    failures++;
  }
}

// The C example's generator and queries.
std::uint32_t state = 12345u;
float next_unit() {
  state = state * 1664525u + 1013904223u;
  return static_cast<float>(state >> 8) / 16777216.0f;
}

TlGeometry query() {
  float ti = 1.4f * next_unit();
  float r = 4.0f * next_unit();
  float ts = 6.2831853f * next_unit();
  float to = 1.4f * next_unit();
  float po = 6.2831853f * next_unit();
  TlGeometry g;
  g.xi = TlVec3{0.0f, 0.0f, 0.0f};
  g.wi = TlVec3{std::sin(ti), 0.0f, -std::cos(ti)};
  g.xo = TlVec3{r * std::cos(ts), r * std::sin(ts), 0.0f};
  g.wo = TlVec3{std::sin(to) * std::cos(po), std::sin(to) * std::sin(po), std::cos(to)};
  g.n = TlVec3{0.0f, 0.0f, 1.0f};
  return g;
}

void print(const char* label, int i, const TlEvaluation& e) {
  std::printf("%s %d", label, i);
  for (float x : e.double_scattering) {
    std::uint32_t u;
    std::memcpy(&u, &x, sizeof u);
    std::printf(" %08x", u);
  }
  for (float x : e.multiple_scattering) {
    std::uint32_t u;
    std::memcpy(&u, &x, sizeof u);
    std::printf(" %08x", u);
  }
  std::printf("\n");
}

void run(const char* label, const translucent::Prepared& p) {
  std::vector<TlGeometry> gs;
  for (int i = 0; i < 64; i++) gs.push_back(query());
  std::vector<TlEvaluation> many = p.evaluate_many(gs);
  for (int i = 0; i < 64; i++) {
    TlEvaluation e = p.evaluate(gs[i]);
    check(std::memcmp(&e, &many[i], sizeof e) == 0, "batch equals single calls");
    print(label, i, e);
  }
}

template <class F>
void expect_error(F f, TlStatus want, const char* what) {
  try {
    f();
    check(false, what);
  } catch (const translucent::Error& e) {
    check(e.status() == want && std::strlen(e.what()) > 0, what);
  }
}

}  // namespace

int main(int argc, char** argv) {
  if (argc != 2) {
    std::fprintf(stderr, "usage: %s SCENE.blob\n", argv[0]);
    return 2;
  }
  std::fprintf(stderr, "translucent %s (C++)\n", translucent::version().c_str());
  const TlMaterial fig1 = {{0.164f, 0.26f, 1.192f}, {0.95f, 0.95f, 0.95f}, 0.3f, 1.3f};
  auto p = translucent::Prepared::with_default_tables(fig1);
  check(p.validity().physical == 1, "validity");
  run("default", p);

  std::ifstream f(argv[1], std::ios::binary);
  std::vector<std::uint8_t> blob((std::istreambuf_iterator<char>(f)),
                                 std::istreambuf_iterator<char>());
  check(!blob.empty(), "reading the blob");
  translucent::Prepared q = [&] {
    auto scene = translucent::Scene::load(blob.data(), blob.size());
    return scene.prepare(scene.find("fig1"));
  }();  // the scene is gone here; q keeps its bytes
  run("scene", q);

  TlMaterial bad = fig1;
  bad.eta = -1.0f;
  expect_error([&] { translucent::Prepared::with_default_tables(bad); },
               TL_STATUS_BAD_MATERIAL, "BAD_MATERIAL as an exception");
  expect_error([&] { translucent::Scene::load(blob.data(), blob.size() / 3); },
               TL_STATUS_BAD_SCENE, "BAD_SCENE as an exception");
  auto scene = translucent::Scene::load(blob.data(), blob.size());
  check(scene.names() == std::vector<std::string>{"fig1"}, "Scene::names");
  expect_error([&] { scene.find("missing"); }, TL_STATUS_UNKNOWN_MATERIAL,
               "UNKNOWN_MATERIAL as an exception");
  expect_error([&] { scene.prepare(99); }, TL_STATUS_INDEX_OUT_OF_RANGE,
               "INDEX_OUT_OF_RANGE as an exception");
  // Exit points by probe segments on the plane z = 0, and the pieces a path tracer adds.
  {
    translucent::ProbeSampler sampler(p);
    const TlVec3 xi = {0.0f, 0.0f, 0.0f}, n = {0.0f, 0.0f, 1.0f}, wi = {0.0f, 0.0f, -1.0f};
    int hits = 0;
    for (int k = 0; k < 64; k++) {
      const float u[4] = {(k % 4) / 4.0f + 0.1f, 0.3f, (k / 4) / 16.0f + 0.01f, 0.7f};
      TlProbe probe = sampler.sample(xi, n, wi, u);
      const float a = probe.start.z, b = probe.end.z;
      if (a * b <= 0.0f && a != b) {
        const float t = a / (a - b);
        const TlVec3 xo = {probe.start.x + t * (probe.end.x - probe.start.x),
                           probe.start.y + t * (probe.end.y - probe.start.y), 0.0f};
        hits += sampler.pdf(xi, n, wi, xo, n) > 0.0f;
      }
    }
    check(hits == 32, "probes along the normal hit the plane with a positive pdf");
    check(sampler.r_max(0) > 0.0f && sampler.r_max(3) == 0.0f, "ProbeSampler::r_max");
    TlGeometry g = {{0, 0, 0}, {0.5f, 0.0f, -0.866f}, {1, 0, 0}, {0.0f, 0.3f, 0.954f}, {0, 0, 1}};
    check(p.single_scattering(g)[0] > 0.0f, "Prepared::single_scattering");
    check(p.effective_albedo()[0].multiple_scattering > 0.0f, "Prepared::effective_albedo");
  }
  translucent::Prepared moved = std::move(p);
  check(moved.get() != nullptr && p.get() == nullptr, "move leaves the source empty");
  if (failures) std::fprintf(stderr, "%d checks failed\n", failures);
  return failures ? 1 : 0;
}
