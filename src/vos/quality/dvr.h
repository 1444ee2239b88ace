#pragma once
// Conventional direct volume rendering (DVR): the paper's Figure 4(a) and the yardstick for
// speed. A standard CPU ray caster in the style of VTK's vtkFixedPointVolumeRayCastMapper:
//
//   * one ray per pixel centre from render/camera.h's pixel_ray(), so DVR images line up
//     pixel for pixel with `vos render` and `vos reference` for the same Camera;
//   * the ray is clipped to the volume's grid box [origin, origin + (dims−1)·spacing] (the
//     domain where trilinear interpolation is defined) and sampled at
//     t_k = t_entry + (k + ½)·Δ, Δ = step · min(spacing) (default step ½ voxel), in world mm;
//   * trilinear interpolation of the raw voxels (native type, no float copy of the volume),
//     then the transfer function on the real value (slope·raw + intercept): colour and
//     opacity by intensity (a TF's position opacity has no meaning without VoS rays and is
//     ignored; a Position-mode TF is refused);
//   * opacity correction for the step: the TF opacity α₀ is defined per one voxel
//     (min spacing), a sample uses α = 1 − (1 − α₀)^(Δ / min spacing), so the picture does not
//     change with the step size (the continuous emission–absorption integral);
//   * front-to-back compositing with compose/composite.h — the same arithmetic as compose()
//     and the exact VoS reference — and early termination once A ≥ the TF's termination;
//   * optional Blinn–Phong shading with a head light, the normal being the normalised world
//     gradient of the trilinear field (central differences, ±1 voxel); two-sided (|n·l|), no
//     shading where the gradient vanishes; c' = c·(ka + kd·|n·l|) + ks·|n·l|^shininess;
//   * the TF is baked into a lookup table of `lut_size` entries over the volume's value range
//     (nearest entry), with the opacity correction folded in.
//
// Empty-space skipping: the grid is cut into macro cells of `macro_cell`³ voxels; each stores
// the min/max raw value of the voxels its samples can touch (the cell plus a one-voxel apron,
// so rounding at cell faces cannot hide a voxel). When a TF is set, a cell whose [min, max]
// maps only to zero-opacity LUT entries is marked empty. The ray walks the macro cells with a
// 3-D DDA (Amanatides–Woo) and takes no samples in empty cells. Samples stay on the same
// lattice t_k whether or not cells are skipped, and a skipped sample would have had α = 0, so
// skipping changes nothing in the image: output is bit-identical with it on or off (tested).
//
// Parallel over 16×16 pixel tiles (TBB); each pixel is computed independently, so the image is
// identical for any thread count.
//
// Output: straight-alpha RGBA8. A pixel's colour is the composited C over `background`
// (premultiplied "over"): A_out = A + (1−A)·bg.a, rgb_out = (C + (1−A)·bg.a·bg.rgb) / A_out.
// The default background (0,0,0,0) leaves uncovered pixels transparent, which is what
// vos compare's foreground mask reads.
#include <cstdint>
#include <vector>

#include <glm/glm.hpp>

#include "vos/compose/transfer_function.h"
#include "vos/core/volume.h"
#include "vos/render/camera.h"
#include "vos/render/png.h"

namespace vos {

struct DvrOptions {
  float step = 0.5f;  // sample spacing in voxels (of the smallest spacing), > 0
  bool shading = false;
  float ambient = 0.3f, diffuse = 0.7f, specular = 0.25f, shininess = 32.0f;
  bool empty_space_skipping = true;
  int macro_cell = 4;          // voxels per macro-cell edge, 2..64 (4 measured fastest)
  int lut_size = 4096;         // TF table entries, 2..65536
  glm::vec4 background{0.0f};  // straight RGBA in [0,1], composited under the volume
};

struct DvrStats {
  double ms = 0.0;
  std::uint64_t rays = 0;           // rays that hit the volume box
  std::uint64_t samples = 0;        // trilinear samples taken
  std::uint64_t composited = 0;     // samples with α > 0
  std::uint64_t cells_skipped = 0;  // empty macro cells stepped over
  std::uint64_t terminated = 0;     // rays stopped early (A ≥ termination)
};

// Prepared renderer: the macro-cell min/max grid is built once per volume, the TF table and
// empty flags once per set_transfer_function(), then render() any number of cameras.
// The Volume must outlive the renderer.
class DvrRenderer {
public:
  // Throws vos::Error("dvr", …) for a volume with fewer than 2 voxels along an axis or bad
  // options.
  explicit DvrRenderer(const Volume& volume, const DvrOptions& options = {});

  // Throws vos::ParamError("tf", …) for a TF without intensity opacity use (Position mode).
  void set_transfer_function(const TransferFunction& tf);
  void set_options(const DvrOptions& options);  // rebuilds what depends on them
  const DvrOptions& options() const { return opt_; }

  Image render(const Camera& camera, DvrStats* stats = nullptr) const;
  void render_into(const Camera& camera, Image& out, DvrStats* stats = nullptr) const;

  // Fraction of macro cells marked empty for the current TF (for reports).
  double empty_fraction() const;

private:
  void build_cells();
  void classify_cells();
  template <class T> void render_tiles(const T* voxels, const Camera& camera, Image& out, DvrStats* stats) const;

  const Volume* vol_;
  DvrOptions opt_;
  TransferFunction tf_;
  bool has_tf_ = false;
  float termination_ = 0.99f;
  // LUT over real values [lut_lo, lut_lo + (n−1)/lut_scale]; index = raw·lut_a + lut_b.
  std::vector<glm::vec4> lut_;  // straight rgb, corrected α
  float lut_a_ = 0.0f, lut_b_ = 0.0f;
  double lut_lo_ = 0.0, lut_hi_ = 1.0;
  glm::ivec3 cells_{0};
  std::vector<float> cell_min_, cell_max_;  // raw units
  std::vector<std::uint8_t> cell_empty_;
};

// The rays of render/camera.h pixel_ray() for every pixel of one frame, with the camera's
// basis and half extents computed once (from view_matrix / projection_matrix) instead of
// per pixel (pixel_ray() recomputes trigonometry per call: ~25 % of a small volume's DVR
// frame). Equal to pixel_ray() up to float rounding (tested to 1e-5).
class PixelRays {
public:
  explicit PixelRays(const Camera& camera);
  Ray at(float px, float py) const;  // px right, py down, pixel centres at +0.5

private:
  glm::vec3 eye_, forward_, right_, up_;
  float sx_scale_, sx_offset_, sy_scale_, sy_offset_;
  bool ortho_;
};

// One-shot convenience.
Image render_dvr(const Volume& volume, const TransferFunction& tf, const Camera& camera, const DvrOptions& options = {},
                 DvrStats* stats = nullptr);

// A camera framing the volume's grid box (centre, half diagonal) — for `vos dvr` on a bare
// volume. To line up with `vos render`, frame the model's mesh instead (same Camera).
Camera volume_camera(const Volume& volume, float azimuth_deg, float elevation_deg, float zoom, int width, int height);

}  // namespace vos
