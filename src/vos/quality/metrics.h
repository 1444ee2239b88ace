#pragma once
// Image-quality metrics for comparing a VoS rendering with a reference: PSNR and SSIM over the
// foreground. Both are written here (no image library), so their exact definitions are ours:
//
// PSNR  10·log10(255² / MSE), MSE the mean squared difference of the R, G and B channels
//       (alpha ignored) over the masked pixels. Identical images give +infinity; an RGB
//       offset of d everywhere gives exactly 20·log10(255/d).
// SSIM  Wang, Bovik, Sheikh & Simoncelli, "Image quality assessment: from error visibility
//       to structural similarity", IEEE TIP 13(4), 2004, with the paper's constants:
//       11×11 circular-symmetric Gaussian window, σ = 1.5, K1 = 0.01, K2 = 0.03, L = 255,
//         SSIM(x,y) = (2μxμy + C1)(2σxy + C2) / ((μx² + μy² + C1)(σx² + σy² + C2)),
//       C1 = (K1·L)², C2 = (K2·L)², computed at every pixel and averaged over the mask.
//       Default on luminance Y = 0.299R + 0.587G + 0.114B (Rec. 601, as the paper's grey-scale
//       reference code); optional per-channel (the mean of the R, G and B SSIMs).
//       Differences from the paper's reference implementation, chosen for masked comparison:
//       (1) no automatic down-sampling of large images; (2) the window is evaluated at every
//       pixel, truncated at the image border and renormalised over the part inside the image
//       (the reference code drops a 5-pixel border instead), so foreground pixels near the
//       edge still count. Images of identical content give exactly 1.
//
// Foreground mask: a pixel counts when it is foreground in EITHER image (a pixel the VoS
// image covers and the reference misses is an error, and vice versa), or where an explicit
// mask image is set. A pixel is background in an image when
//   - the image carries coverage in alpha (some pixel has alpha < 255): alpha == 0;
//   - otherwise (fully opaque images): its RGB equals the background colour, which is given
//     explicitly or taken from that image's top-left pixel.
// Mask images: foreground where max(R,G,B) ≥ 128 and alpha > 0.
//
// Deterministic for any thread count: rows are processed in parallel, per-row sums are
// combined in row order.
#include <cstddef>
#include <cstdint>
#include <optional>
#include <vector>

#include <glm/glm.hpp>

namespace vos {

// A read-only view of an RGBA8 image, row-major, top row first.
struct ImageView {
  int width = 0;
  int height = 0;
  const glm::u8vec4* pixels = nullptr;
  std::size_t size() const { return std::size_t(width) * std::size_t(height); }
  const glm::u8vec4& at(int x, int y) const { return pixels[std::size_t(y) * width + x]; }
};

enum class SsimMode { Luminance, PerChannel };

struct MetricsOptions {
  SsimMode ssim_mode = SsimMode::Luminance;
  std::optional<glm::u8vec3> background;            // for opaque images; default: each image's top-left pixel
  const std::vector<std::uint8_t>* mask = nullptr;  // explicit mask (1 = foreground), overrides
};

struct ImageMetrics {
  double psnr = 0.0;       // dB; +infinity when the masked pixels are identical
  double ssim = 0.0;       // mean SSIM over the masked pixels, in [-1, 1]
  double mse = 0.0;        // per channel, 0..255² units
  double max_abs = 0;      // largest per-channel difference over the mask
  std::size_t pixels = 0;  // masked (foreground) pixels
};

// Foreground of one image per the rules above (1 = foreground).
std::vector<std::uint8_t> foreground(const ImageView& img, std::optional<glm::u8vec3> background = std::nullopt);
// Union of both images' foregrounds. Throws vos::Error if the sizes differ.
std::vector<std::uint8_t> foreground_union(const ImageView& a, const ImageView& b,
                                           std::optional<glm::u8vec3> background = std::nullopt);
// A mask image → 1/0 mask (max(R,G,B) ≥ 128 and alpha > 0).
std::vector<std::uint8_t> mask_from_image(const ImageView& m);

// PSNR and SSIM of b against a over the mask (options.mask, else the foreground union).
// Throws vos::Error("compare", ...) if the sizes differ or a mask has the wrong size.
// With no masked pixels: pixels = 0, psnr = +inf, ssim = 1 (callers decide if that is an error).
ImageMetrics compare_images(const ImageView& a, const ImageView& b, const MetricsOptions& opt = {});

// Lower-level pieces, exposed for tests.
double psnr_from_mse(double mse);  // +inf for 0
// SSIM map of two single-channel planes (values 0..255), width×height, as described above.
std::vector<double> ssim_map(const std::vector<double>& x, const std::vector<double>& y, int width, int height);

}  // namespace vos
