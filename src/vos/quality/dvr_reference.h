#pragma once
// The volume-rendering reference (`vos reference --kind dvr`, the default yardstick of
// `vos evaluate`): what a user compares VoS with — `vos dvr` of the same TF and camera —
// restricted to what VoS can show, the inside of its surface.
//
// Per pixel (render/camera.h pixel rays through pixel centres, the camera of `vos render`):
//   1. start: the first front-facing hit of the view ray on the model's mesh (TriangleBvh,
//      back faces culled like the renderer's). If the eye itself is inside the volume box and
//      inside S (trilinear value on the inside of the iso value), the ray starts at the eye
//      instead — then it samples exactly where `vos dvr` samples (t0 = 0 for both);
//   2. the march of previs/ray_march.h along the view direction from there: trilinear samples
//      at t_k = (k + ½)·Δ, Δ = the model's step (default ½ voxel, as `vos dvr`), until the
//      ray leaves S (first exit, with the model's outside tolerance) or, for `--ray-end last`
//      models, the last exit — the same rule, on the same samples, that the model's profile
//      lines follow;
//   3. every sample composited as `vos dvr` composites it (quality/dvr.h): the nearest entry of
//      the shared DVR table (compose/dvr_table.h: the TF over the volume's range, kDvrTableEntries
//      entries, α corrected for Δ per the smallest spacing), head-light Blinn–Phong with the
//      trilinear gradient when shading is on, the TF's early termination;
//   4. the pixel is the composited colour over the background with DVR's formula
//      (A_out = A + (1 − A)·bg.a, rgb = (C + (1 − A)·bg.a·bg.rgb)/A_out). The TF's legacy
//      surface blend (vosBlendSurface) is ignored, as `vos dvr` ignores it: the yardstick is
//      what users compare VoS with, so a blended VoS picture is scored against the unblended
//      volume rendering. (The Profile kind below does blend: it is VoS's own look.)
// Hence: where a DVR ray never leaves S before the volume border (eye inside S), the reference
// equals `vos dvr` pixel for pixel; and ray_color(vertex, −line direction) equals what a
// lossless (tolerance 0) profile store holds for that line.
//
// ExactKind::Profile ("vos" kind for profile models): the same march, then the model's own
// profile fit (tolerance, quantization) and compose_profile_ray() — exactly what VoS would show
// with infinitely many lines (the reference for the direction/surface sampling error alone).
//
// Parallel over 16×16 tiles, each pixel independent: identical for any thread count.
#include <cstdint>
#include <vector>

#include <glm/glm.hpp>

#include "vos/compose/composite.h"
#include "vos/compose/dvr_table.h"
#include "vos/compose/profile_ray.h"
#include "vos/compose/transfer_function.h"
#include "vos/core/volume.h"
#include "vos/model/vos_model.h"
#include "vos/previs/profile_cast.h"
#include "vos/previs/ray_march.h"
#include "vos/quality/bvh.h"
#include "vos/render/camera.h"
#include "vos/render/png.h"

namespace vos {

struct DvrReferenceOptions {
  bool shading = false;  // per-sample head-light shading (vos dvr --shading)
  SampleLight light;
  glm::vec4 background{0.0f, 0.0f, 0.0f, 1.0f};  // straight RGBA 0..1
  bool profile = false;                          // composite the model's profile fit instead of every sample (kind vos)
};

struct DvrReferenceStats {
  double ms = 0.0;
  std::uint64_t pixels_hit = 0;  // pixels whose ray started (surface hit or eye inside)
  std::uint64_t samples = 0;     // lattice samples on the rays
  std::uint64_t eye_inside = 0;  // pixels whose ray started at the eye
};

class DvrReference {
public:
  // `mesh` and `volume` must outlive the reference; `params` are the model's (iso, inside,
  // step, tolerance, ray end, profile tolerance).
  DvrReference(const Mesh& mesh, const Volume& volume, const PrecomputeParams& params);
  DvrReference(const DvrReference&) = delete;  // profile_tables_ points at tf_
  DvrReference& operator=(const DvrReference&) = delete;

  // Bakes the TF (and, for the profile kind, the store-like quantization) for render()/ray_color().
  void set_transfer_function(const TransferFunction& tf, const DvrReferenceOptions& options);

  // The composited ray from `origin` along `dir` (unit), resolved like a LineColors entry.
  glm::u8vec4 ray_color(glm::vec3 origin, glm::vec3 dir) const;
  // The same, unresolved (premultiplied colour and transmittance); `samples` receives K.
  RayAccumulator ray(glm::vec3 origin, glm::vec3 dir, std::uint32_t* samples = nullptr) const;

  Image render(const Camera& camera, DvrReferenceStats* stats = nullptr) const;

  const TriangleBvh& bvh() const { return bvh_; }
  double bvh_ms() const { return bvh_ms_; }
  const MarchVolume& march() const { return mv_; }

private:
  template <class T> RayAccumulator ray_t(const T* voxels, glm::vec3 origin, glm::vec3 dir, std::uint32_t* k,
                                          std::vector<float>& values) const;

  const Mesh* mesh_;
  const Volume* vol_;
  PrecomputeParams params_;
  MarchVolume mv_;
  TriangleBvh bvh_;
  double bvh_ms_ = 0.0;
  TransferFunction tf_;
  DvrReferenceOptions opt_;
  DvrTable table_;
  float lut_a_ = 0.0f, lut_b_ = 0.0f;  // raw value → table entry coordinate, as quality/dvr.cpp
  float stop_t_ = 0.01f;
  bool blend_ = false;
  glm::vec3 surface_{0.85f};
  // Profile kind: a one-ray store's quantization and the profile composition tables.
  SampleStore quant_;
  DvrTable profile_table_;
  ProfileTables profile_tables_;
  ProfileEncoder encoder_;  // prepare_profile_store()'s, as the cast uses it
  bool has_tf_ = false;
};

}  // namespace vos
