// translucent: a header-only C++17 wrapper over the C interface (translucent.h). Hand-written,
// not generated: owning handles (move-only, freed by their destructors) and exceptions for
// status codes. Every call is the C call underneath, so values are the same bit for bit.
#ifndef TRANSLUCENT_HPP
#define TRANSLUCENT_HPP

#include "translucent.h"

#include <array>
#include <cstddef>
#include <cstdint>
#include <stdexcept>
#include <string>
#include <vector>

namespace translucent {

// A failed call: its status code and the library's message for it.
class Error : public std::runtime_error {
 public:
  explicit Error(TlStatus status)
      : std::runtime_error(tl_status_message(status)), status_(status) {}
  TlStatus status() const noexcept { return status_; }

 private:
  TlStatus status_;
};

inline void check(TlStatus s) {
  if (s != TL_STATUS_OK) throw Error(s);
}

// A prepared material: immutable, safe to share between threads, freed on destruction.
class Prepared {
 public:
  // The material on the embedded default tables; throws Error(TL_STATUS_BAD_MATERIAL) for a
  // parameter outside its physical domain.
  static Prepared with_default_tables(const TlMaterial& m) {
    TlPrepared* p = nullptr;
    check(tl_prepare_default(&m, &p));
    return Prepared(p);
  }

  Prepared(Prepared&& o) noexcept : p_(o.p_) { o.p_ = nullptr; }
  Prepared& operator=(Prepared&& o) noexcept {
    if (this != &o) {
      tl_prepared_free(p_);
      p_ = o.p_;
      o.p_ = nullptr;
    }
    return *this;
  }
  Prepared(const Prepared&) = delete;
  Prepared& operator=(const Prepared&) = delete;
  ~Prepared() { tl_prepared_free(p_); }

  TlEvaluation evaluate(const TlGeometry& g, const TlOptions& o = tl_options_default()) const {
    TlEvaluation e;
    check(tl_evaluate(p_, &g, &o, &e));
    return e;
  }

  // The same values as evaluate() per geometry, bit for bit.
  std::vector<TlEvaluation> evaluate_many(const std::vector<TlGeometry>& gs,
                                          const TlOptions& o = tl_options_default()) const {
    std::vector<TlEvaluation> out(gs.size());
    check(tl_evaluate_many(p_, gs.data(), gs.size(), &o, out.data()));
    return out;
  }

  // This query's albedo (e.g. a texel) instead of the material's.
  TlEvaluation evaluate_with_albedo(const TlGeometry& g, const float albedo[3],
                                    const TlOptions& o = tl_options_default()) const {
    TlEvaluation e;
    check(tl_evaluate_with_albedo(p_, &g, &o, albedo, &e));
    return e;
  }

  TlValidity validity() const {
    TlValidity v;
    check(tl_prepared_validity(p_, &v));
    return v;
  }

  // Single scattering at the exit point as a BRDF per channel, 1/sr.
  std::array<float, 3> single_scattering(const TlGeometry& g) const {
    std::array<float, 3> out{};
    check(tl_single_scattering(p_, &g, out.data()));
    return out;
  }

  // Each channel's reflectance per order at normal incidence.
  std::array<TlReflectance, 3> effective_albedo() const {
    std::array<TlReflectance, 3> out{};
    check(tl_prepared_effective_albedo(p_, out.data()));
    return out;
  }

  const TlPrepared* get() const noexcept { return p_; }

 private:
  friend class Scene;
  explicit Prepared(TlPrepared* p) : p_(p) {}
  TlPrepared* p_;
};

// The probe-ray exit-point sampler of a material; owns what it reads (may outlive it).
class ProbeSampler {
 public:
  explicit ProbeSampler(const Prepared& p, float fraction = 0.999f) {
    check(tl_probe_sampler_new(p.get(), fraction, &s_));
  }
  ProbeSampler(ProbeSampler&& o) noexcept : s_(o.s_) { o.s_ = nullptr; }
  ProbeSampler& operator=(ProbeSampler&& o) noexcept {
    if (this != &o) {
      tl_probe_sampler_free(s_);
      s_ = o.s_;
      o.s_ = nullptr;
    }
    return *this;
  }
  ProbeSampler(const ProbeSampler&) = delete;
  ProbeSampler& operator=(const ProbeSampler&) = delete;
  ~ProbeSampler() { tl_probe_sampler_free(s_); }

  TlProbe sample(TlVec3 xi, TlVec3 n, TlVec3 wi, const float u[4]) const {
    TlProbe out;
    check(tl_probe_sample(s_, xi, n, wi, u, &out));
    return out;
  }
  float pdf(TlVec3 xi, TlVec3 n, TlVec3 wi, TlVec3 xo, TlVec3 no) const noexcept {
    return tl_probe_pdf(s_, xi, n, wi, xo, no);
  }
  float r_max(std::uint32_t channel) const noexcept { return tl_probe_r_max(s_, channel); }

 private:
  TlProbeSampler* s_ = nullptr;
};

// A material baked into a lookup table (tl_baked_*): orders >= 2 at a few times a dipole's
// cost, at the table's accuracy (docs/baked.md). Owns its values; freed on destruction.
class Baked {
 public:
  // Bakes `p` with `o` (nodes, cell centres and the fit: seconds on one thread, 19 MB of
  // scratch while it runs) and evaluates it with the sigma_t, g and eta of
  // `m` (the material `p` was prepared from, or the same with its three sigma_t multiplied by
  // one factor: the table holds the ratios of the channels' sigma_t).
  static Baked bake(const Prepared& p, const TlMaterial& m,
                    const TlOptions& o = tl_options_default()) {
    float r_max = 0.0f;
    std::vector<uint16_t> values = fitted(p, o, &r_max);
    TlBaked* b = nullptr;
    check(tl_baked_new(values.data(), values.size(), r_max, &m, &b));
    return Baked(b);
  }

  // The same bake as a baked-table file (tl_baked_write_file: the codes, `m`, r_max and the
  // samples of `o`), to store and load later with from_file.
  static std::vector<std::uint8_t> bake_file(const Prepared& p, const TlMaterial& m,
                                             const TlOptions& o = tl_options_default()) {
    float r_max = 0.0f;
    std::vector<uint16_t> values = fitted(p, o, &r_max);
    std::vector<std::uint8_t> file(tl_baked_file_len());
    check(tl_baked_write_file(values.data(), values.size(), r_max, &m, o.samples, file.data(),
                              file.size()));
    return file;
  }

  // A baked-table file (validated completely; copied). Writes the material and r_max it
  // records where the pointers are not null. Throws Error(TL_STATUS_BAD_BAKED_FILE) for bytes
  // that are not a file this library reads (e.g. baked by a version with another grid).
  static Baked from_file(const std::uint8_t* bytes, std::size_t len,
                         TlMaterial* material = nullptr, float* r_max = nullptr) {
    TlBaked* b = nullptr;
    check(tl_baked_from_file(bytes, len, material, r_max, &b));
    return Baked(b);
  }

  Baked(Baked&& o) noexcept : b_(o.b_) { o.b_ = nullptr; }
  Baked& operator=(Baked&& o) noexcept {
    if (this != &o) {
      tl_baked_free(b_);
      b_ = o.b_;
      o.b_ = nullptr;
    }
    return *this;
  }
  Baked(const Baked&) = delete;
  Baked& operator=(const Baked&) = delete;
  ~Baked() { tl_baked_free(b_); }

  // Orders >= 2 per channel, 1/(unit^2 sr) per unit incident power.
  std::array<float, 3> evaluate(const TlGeometry& g) const {
    std::array<float, 3> out{};
    check(tl_baked_evaluate(b_, &g, out.data()));
    return out;
  }

 private:
  explicit Baked(TlBaked* b) : b_(b) {}
  // The fitted codes of `p` with `o` over the default r_max (written to `r_max`).
  static std::vector<uint16_t> fitted(const Prepared& p, const TlOptions& o, float* r_max) {
    check(tl_baked_default_r_max(p.get(), r_max));
    std::vector<uint16_t> values(tl_baked_len());
    size_t filled = 0;
    check(tl_baked_bake(p.get(), &o, *r_max, 0, values.data(), values.size(), &filled));
    std::vector<uint16_t> centres(tl_baked_centre_len());
    check(tl_baked_bake_centres(p.get(), &o, *r_max, 0, centres.data(), centres.size(),
                                &filled));
    std::vector<float> scratch(tl_baked_fit_scratch_len());
    check(tl_baked_fit(values.data(), values.size(), centres.data(), centres.size(),
                       scratch.data(), scratch.size()));
    return values;
  }
  TlBaked* b_;
};

// A scene blob loaded from bytes (copied: the caller's buffer may go at once).
class Scene {
 public:
  // Throws Error(TL_STATUS_BAD_SCENE) for bytes that are not a valid blob.
  static Scene load(const std::uint8_t* bytes, std::size_t len) {
    TlScene* s = nullptr;
    check(tl_scene_load(bytes, len, &s));
    return Scene(s);
  }

  Scene(Scene&& o) noexcept : s_(o.s_) { o.s_ = nullptr; }
  Scene& operator=(Scene&& o) noexcept {
    if (this != &o) {
      tl_scene_free(s_);
      s_ = o.s_;
      o.s_ = nullptr;
    }
    return *this;
  }
  Scene(const Scene&) = delete;
  Scene& operator=(const Scene&) = delete;
  ~Scene() { tl_scene_free(s_); }

  std::uint32_t size() const noexcept { return tl_scene_material_count(s_); }

  // The materials' names, in index order.
  std::vector<std::string> names() const {
    std::vector<std::string> out;
    for (std::uint32_t i = 0; i < size(); i++) {
      std::size_t n = 0;
      const std::uint8_t* p = tl_scene_material_name(s_, i, &n);
      out.emplace_back(reinterpret_cast<const char*>(p), n);
    }
    return out;
  }

  // Throws Error(TL_STATUS_UNKNOWN_MATERIAL) if no material has this name.
  std::uint32_t find(const std::string& name) const {
    std::uint32_t i = 0;
    check(tl_scene_find(s_, name.c_str(), &i));
    return i;
  }

  // Material `index` for positions in units of `metres_per_unit` metres (0: the blob's own
  // unit). The result keeps the bytes it reads alive: it may outlive this scene.
  Prepared prepare(std::uint32_t index, float metres_per_unit = 0.0f) const {
    TlPrepared* p = nullptr;
    check(tl_scene_prepare(s_, index, metres_per_unit, &p));
    return Prepared(p);
  }

 private:
  explicit Scene(TlScene* s) : s_(s) {}
  TlScene* s_;
};

inline std::string version() { return tl_version(); }

}  // namespace translucent

#endif
