/* The C interface end to end (built and run by .ci/run):
 *
 *   example SCENE.blob
 *
 * prepares a material from the embedded default tables and one from a scene blob, evaluates a
 * fixed set of queries singly and as a batch, and prints every result's bits, one query per
 * line, in the format of `cargo run -p translucent-c --example reference`, so the two outputs
 * can be compared byte for byte. Then it provokes every error code and checks each is returned.
 * Exit status 0 when every check passed. */
#include "translucent.h"

#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

static int failures = 0;

static void check(int ok, const char *what) {
  if (!ok) {
    fprintf(stderr, "FAILED: %s\n", what);
    failures++;
  }
}

/* The queries: a small linear congruential generator, the same in examples/reference.rs
 * (6.2831853f is the float nearest 2 pi, Rust's f32 TAU). */
static uint32_t state = 12345u;
static float next_unit(void) {
  state = state * 1664525u + 1013904223u;
  return (float)(state >> 8) / 16777216.0f;
}

static TlGeometry query(void) {
  TlGeometry g;
  float ti = 1.4f * next_unit();
  float r = 4.0f * next_unit();
  float ts = 6.2831853f * next_unit();
  float to = 1.4f * next_unit();
  float po = 6.2831853f * next_unit();
  g.xi = (TlVec3){0.0f, 0.0f, 0.0f};
  g.wi = (TlVec3){sinf(ti), 0.0f, -cosf(ti)};
  g.xo = (TlVec3){r * cosf(ts), r * sinf(ts), 0.0f};
  g.wo = (TlVec3){sinf(to) * cosf(po), sinf(to) * sinf(po), cosf(to)};
  g.n = (TlVec3){0.0f, 0.0f, 1.0f};
  return g;
}

static uint32_t bits(float x) {
  uint32_t u;
  memcpy(&u, &x, sizeof u);
  return u;
}

static void print(const char *label, int i, const TlEvaluation *e) {
  printf("%s %d", label, i);
  for (int c = 0; c < 3; c++) printf(" %08x", bits(e->double_scattering[c]));
  for (int c = 0; c < 3; c++) printf(" %08x", bits(e->multiple_scattering[c]));
  printf("\n");
}

enum { QUERIES = 64 };

static void run(const char *label, const TlPrepared *p) {
  TlOptions opts = tl_options_default();
  TlGeometry geos[QUERIES];
  TlEvaluation one[QUERIES], many[QUERIES];
  for (int i = 0; i < QUERIES; i++) {
    geos[i] = query();
    check(tl_evaluate(p, &geos[i], &opts, &one[i]) == TL_STATUS_OK, "tl_evaluate");
  }
  check(tl_evaluate_many(p, geos, QUERIES, &opts, many) == TL_STATUS_OK, "tl_evaluate_many");
  check(memcmp(one, many, sizeof one) == 0, "batch equals single calls bit for bit");
  for (int i = 0; i < QUERIES; i++) print(label, i, &one[i]);
}

static unsigned char *read_file(const char *path, size_t *len) {
  FILE *f = fopen(path, "rb");
  if (!f) return NULL;
  fseek(f, 0, SEEK_END);
  long n = ftell(f);
  fseek(f, 0, SEEK_SET);
  unsigned char *b = malloc((size_t)n);
  if (b && fread(b, 1, (size_t)n, f) != (size_t)n) {
    free(b);
    b = NULL;
  }
  fclose(f);
  *len = (size_t)n;
  return b;
}

int main(int argc, char **argv) {
  if (argc != 2) {
    fprintf(stderr, "usage: %s SCENE.blob\n", argv[0]);
    return 2;
  }
  fprintf(stderr, "translucent %s\n", tl_version());
  for (uint32_t k = 0; k < 3; k++) {
    size_t n = 0;
    const uint8_t *text = tl_default_table_provenance(k, &n);
    check(text != NULL && n > 0, "default table provenance");
    fprintf(stderr, "table %u: %.*s\n", k, (int)n, (const char *)text);
  }
  check(tl_default_table_provenance(3, &(size_t){0}) == NULL, "provenance of an unknown table");

  /* The paper's Figure 1 material on the embedded default tables. */
  TlMaterial fig1 = {{0.164f, 0.26f, 1.192f}, {0.95f, 0.95f, 0.95f}, 0.3f, 1.3f};
  TlPrepared *p = NULL;
  check(tl_prepare_default(&fig1, &p) == TL_STATUS_OK, "tl_prepare_default");
  TlValidity v;
  check(tl_prepared_validity(p, &v) == TL_STATUS_OK && v.physical && v.profiles,
        "validity of the Figure 1 material");
  TlOptions defaults = tl_options_default();
  uint32_t work = 0;
  check(tl_prepared_double_evaluations(p, &defaults, &work) == TL_STATUS_OK && work > 0,
        "tl_prepared_double_evaluations");
  fprintf(stderr, "double scattering: %u four-lane integrand evaluations per RGB evaluation\n",
          (unsigned)work);
  run("default", p);

  /* A scene blob from bytes; the bytes are copied, so they can be freed at once. */
  size_t len = 0;
  unsigned char *blob = read_file(argv[1], &len);
  check(blob != NULL, "reading the blob");
  TlScene *scene = NULL;
  check(tl_scene_load(blob, len, &scene) == TL_STATUS_OK, "tl_scene_load");
  free(blob);
  uint32_t index = 99;
  check(tl_scene_find(scene, "fig1", &index) == TL_STATUS_OK && index == 0, "tl_scene_find");
  check(tl_scene_material_count(scene) >= 1, "tl_scene_material_count");
  size_t name_len = 0;
  const uint8_t *name = tl_scene_material_name(scene, 0, &name_len);
  check(name != NULL && name_len == 4 && memcmp(name, "fig1", 4) == 0, "tl_scene_material_name");
  TlPrepared *q = NULL;
  check(tl_scene_prepare(scene, index, 0.0f, &q) == TL_STATUS_OK, "tl_scene_prepare");
  tl_scene_free(scene); /* q keeps the bytes it reads alive */
  run("scene", q);

  /* From what an artist sets: a skin-like surface colour and mean free paths (mm); the
     material's effective albedo gives the colour back. */
  float surface[3] = {0.48f, 0.22f, 0.12f}, mfp[3] = {1.2f, 0.6f, 0.3f};
  TlMaterial skin;
  check(tl_material_from_surface_albedo(surface, mfp, 0.0f, 1.4f, &skin) == TL_STATUS_OK,
        "tl_material_from_surface_albedo");
  TlPrepared *sp = NULL;
  check(tl_prepare_default(&skin, &sp) == TL_STATUS_OK, "prepare the artist material");
  TlReflectance rho[3];
  check(tl_prepared_effective_albedo(sp, rho) == TL_STATUS_OK, "tl_prepared_effective_albedo");
  for (int c = 0; c < 3; c++) {
    float total = rho[c].single_scattering + rho[c].double_scattering + rho[c].multiple_scattering;
    check(fabsf(total - surface[c]) < 1e-4f, "effective albedo round trip");
  }
  tl_prepared_free(sp);
  float too_bright[3] = {0.48f, 1.5f, 0.12f};
  check(tl_material_from_surface_albedo(too_bright, mfp, 0.0f, 1.4f, &skin) ==
            TL_STATUS_BAD_SURFACE_ALBEDO,
        "BAD_SURFACE_ALBEDO");
  check(tl_material_from_surface_albedo(surface, mfp, 0.0f, -1.0f, &skin) == TL_STATUS_BAD_MATERIAL,
        "BAD_MATERIAL from surface albedo");

  /* Single scattering as a BRDF at the exit point, and a pair on a curved surface. */
  {
    TlGeometry q1 = {{0.0f, 0.0f, 0.0f}, {0.5f, 0.0f, -0.866f}, {1.0f, 0.5f, 0.0f},
                     {0.0f, 0.3f, 0.954f}, {0.0f, 0.0f, 1.0f}};
    float f1[3];
    check(tl_single_scattering(p, &q1, f1) == TL_STATUS_OK && f1[0] >= 0.0f && isfinite(f1[0]),
          "tl_single_scattering");
    TlVec3 no = {0.1f, 0.0f, 0.995f};
    TlGeometry curved;
    check(tl_geometry_from_two_normals(q1.xi, q1.n, q1.wi, q1.xo, no, q1.wo, &curved) ==
              TL_STATUS_OK,
          "tl_geometry_from_two_normals");
    TlEvaluation ec;
    TlOptions o = tl_options_default();
    check(tl_evaluate(p, &curved, &o, &ec) == TL_STATUS_OK && isfinite(ec.double_scattering[0]),
          "evaluate a curved pair");
  }

  /* Every error code. */
  TlEvaluation e;
  TlOptions opts = tl_options_default();
  TlGeometry g = query();
  /* A per-query albedo (a texture's value) equal to the material's gives the same bits. */
  float own[3] = {0.95f, 0.95f, 0.95f};
  TlEvaluation a1, a2;
  check(tl_evaluate_with_albedo(p, &g, &opts, own, &a1) == TL_STATUS_OK &&
            tl_evaluate(p, &g, &opts, &a2) == TL_STATUS_OK && memcmp(&a1, &a2, sizeof a1) == 0,
        "tl_evaluate_with_albedo with the material's albedo");
  check(tl_evaluate_with_albedo(p, &g, &opts, NULL, &a1) == TL_STATUS_NULL_POINTER,
        "NULL_POINTER albedo");
  check(tl_evaluate(NULL, &g, &opts, &e) == TL_STATUS_NULL_POINTER, "NULL_POINTER");
  check(tl_evaluate_many(p, NULL, 3, &opts, &e) == TL_STATUS_NULL_POINTER, "NULL_POINTER batch");
  TlMaterial bad = fig1;
  bad.g = NAN;
  TlPrepared *none = NULL;
  check(tl_prepare_default(&bad, &none) == TL_STATUS_BAD_MATERIAL && none == NULL,
        "BAD_MATERIAL");
  unsigned char junk[64] = {'T', 'R', 'N', 'S', 'C', 'E', 'N', 'E'};
  TlScene *s2 = NULL;
  check(tl_scene_load(junk, sizeof junk, &s2) == TL_STATUS_BAD_SCENE && s2 == NULL, "BAD_SCENE");
  blob = read_file(argv[1], &len);
  check(tl_scene_load(blob, len / 2, &s2) == TL_STATUS_BAD_SCENE, "BAD_SCENE truncated");
  check(tl_scene_load(blob, len, &s2) == TL_STATUS_OK, "reload");
  free(blob);
  check(tl_scene_find(s2, "no such material", &index) == TL_STATUS_UNKNOWN_MATERIAL,
        "UNKNOWN_MATERIAL");
  check(tl_scene_find(s2, "\xff\xfe", &index) == TL_STATUS_BAD_NAME, "BAD_NAME");
  check(tl_scene_prepare(s2, 1000, 0.0f, &none) == TL_STATUS_INDEX_OUT_OF_RANGE,
        "INDEX_OUT_OF_RANGE");
  check(tl_scene_prepare(s2, 0, -1.0f, &none) == TL_STATUS_BAD_UNIT, "BAD_UNIT");
  for (int s = 0; s <= TL_STATUS_BAD_SURFACE_ALBEDO; s++)
    check(strlen(tl_status_message((TlStatus)s)) > 0, "tl_status_message");
  tl_scene_free(s2);
  tl_prepared_free(p);
  tl_prepared_free(q);
  tl_prepared_free(NULL);
  tl_scene_free(NULL);
  if (failures) fprintf(stderr, "%d checks failed\n", failures);
  return failures ? 1 : 0;
}
