#pragma once
// The exact VoS reference: what VoS would show with infinitely many observation lines.
//
// For every pixel (render/camera.h pixel_ray() through the pixel centre, the same camera as
// `vos render`):
//   1. the first front-facing intersection of the view ray with the model's iso-surface mesh
//      (TriangleBvh: exact ray–triangle, back faces culled like the renderer's);
//   2. from the hit point, the SAME traversal as pre-visualization (previs/ray_cast.h
//      cast_ray(): same exact DDA, start rule, end rule (first/last exit), same high-pass
//      flags and threshold) along the pixel's true view direction (inward = view direction);
//   3. the samples quantized exactly as the SampleStore stores them (intensity code from
//      CastVolume::quantize, t = round(255·distance/length)), so the only difference to a
//      stored ray is its direction and origin;
//   4. the same transfer function evaluation and front-to-back compositing as
//      compose_reference() (compose/composite.h: shade_sample, composite_ray with the TF's
//      early termination, resolve_ray with the TF's surface blend), rounded to RGBA8 like a
//      LineColors entry;
//   5. the same surface rendering as vos render's fragment stage: with shading on, the
//      head-light Blinn–Phong of render/line_selection.h shade() with the barycentrically
//      interpolated mesh normal, and the pixel written opaque; pixels that miss the surface
//      get the background.
// So ray_color(vertex, line direction) reproduces the stored LineColors entry of that
// (vertex, line) exactly (tested), and a reference image differs from a VoS image only by the
// VoS approximation: nearest/blended observation line instead of the true direction, and
// per-vertex colours interpolated over faces instead of per-pixel rays.
// Not modelled: MSAA edge blending of the renderer (the reference takes one ray per pixel
// centre; compare with RenderOptions::samples = 1 for pixel-exact silhouettes).
//
// Parallel over 16×16 pixel tiles (TBB), each pixel independent: identical output for any
// thread count. Deterministic: no random sampling anywhere.
#include <cstdint>
#include <vector>

#include <glm/glm.hpp>

#include "vos/compose/transfer_function.h"
#include "vos/previs/ray_cast.h"
#include "vos/quality/bvh.h"
#include "vos/render/camera.h"
#include "vos/render/png.h"
#include "vos/render/render_options.h"
#include "vos/surface/mesh.h"

namespace vos {

struct ReferenceOptions {
  bool shading = false;
  ShadingParams light;
  glm::vec4 background{0.0f, 0.0f, 0.0f, 1.0f};  // straight RGBA 0..1, as RenderOptions
};

struct ReferenceStats {
  double ms = 0.0;
  std::uint64_t pixels_hit = 0;
  std::uint64_t samples = 0;  // samples met along the exact rays
  std::uint64_t voxel_steps = 0;
};

// The transfer function baked over the store's quantization: per intensity code the colour
// and intensity opacity factor, per position code the position factor — the values
// compose_reference() evaluates, computed once.
struct ReferenceTables {
  std::vector<glm::vec3> color;        // by intensity code (65536)
  std::vector<float> intensity_alpha;  // by intensity code
  std::vector<float> position_alpha;   // by position code (256)
  float termination = 0.99f;
  bool blend_surface = true;
  glm::vec3 surface_color{0.85f};
};
ReferenceTables make_reference_tables(const TransferFunction& tf, const CastVolume& cv);

// Reusable per-thread scratch for ray_color().
struct ReferenceScratch {
  std::vector<std::uint16_t> codes;
  std::vector<float> distance;
};

class ExactReference {
public:
  // Builds the BVH over `mesh`. `mesh` and `cv` must outlive the reference; `cv` must be
  // prepared from the model's source volume with the model's parameters.
  ExactReference(const Mesh& mesh, const CastVolume& cv);

  // The composited RGBA8 of one ray from `origin` along `dir_inward` (unit), exactly as a
  // LineColors entry would hold it for a stored ray with that origin and direction.
  glm::u8vec4 ray_color(const ReferenceTables& tables, glm::vec3 origin, glm::vec3 dir_inward,
                        ReferenceScratch& scratch, RayResult* ray = nullptr) const;

  Image render(const Camera& camera, const TransferFunction& tf, const ReferenceOptions& options = {},
               ReferenceStats* stats = nullptr) const;
  Image render(const Camera& camera, const ReferenceTables& tables, const ReferenceOptions& options = {},
               ReferenceStats* stats = nullptr) const;

  const TriangleBvh& bvh() const { return bvh_; }
  double bvh_ms() const { return bvh_ms_; }

private:
  const Mesh* mesh_;
  const CastVolume* cv_;
  TriangleBvh bvh_;
  double bvh_ms_ = 0.0;
};

}  // namespace vos
