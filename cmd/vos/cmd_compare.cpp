// vos compare — PSNR and SSIM of two images over the foreground (quality/metrics.h: both
// metrics written here; SSIM after Wang et al. 2004, 11×11 Gaussian window σ = 1.5, on Rec. 601
// luminance by default).
//
//   vos compare a.png b.png [--mask m.png] [--background R,G,B] [--ssim luma|rgb] [--diff d.png] [--json]
//
// Foreground: pixels that are foreground in either image — alpha > 0 where an image carries
// alpha, else RGB different from the background colour (--background in 0..255, default each
// image's top-left pixel) — or the pixels set in --mask (max(R,G,B) ≥ 128 and alpha > 0).
// --diff writes |a − b| per channel ×4 over the mask (opaque black elsewhere).
#include <cmath>
#include <cstdio>
#include <memory>
#include <string>
#include <vector>

#include "commands.h"
#include "vos/core/error.h"
#include "vos/quality/metrics.h"
#include "vos/render/png.h"

namespace vos::cmd {

Command add_compare_command(CLI::App& app) {
  auto* sub = app.add_subcommand("compare", "PSNR and SSIM of two PNG images over the foreground");
  struct Opts {
    std::string a, b, mask, diff, ssim = "luma";
    std::vector<int> background;
    bool json = false;
  };
  auto o = std::make_shared<Opts>();
  sub->add_option("a", o->a, "First image (the reference)")->required();
  sub->add_option("b", o->b, "Second image")->required();
  sub->add_option("--mask", o->mask, "Mask PNG: compare only where max(R,G,B) >= 128 and alpha > 0");
  sub->add_option("--background", o->background, "Background colour R,G,B in 0..255 for opaque images")
      ->expected(3)
      ->delimiter(',');
  sub->add_option("--ssim", o->ssim, "SSIM on luma (Rec. 601 luminance) or rgb (mean of the channels)")
      ->check(CLI::IsMember({"luma", "rgb"}))
      ->capture_default_str();
  sub->add_option("--diff", o->diff, "Write |a-b| x4 over the foreground to this PNG");
  sub->add_flag("--json", o->json, "Print one JSON object instead of text");

  return {sub, [o] {
            const Image a = read_png(o->a), b = read_png(o->b);
            if (a.width != b.width || a.height != b.height)
              throw Error(o->b, "is " + std::to_string(b.width) + "x" + std::to_string(b.height) + ", " + o->a +
                                    " is " + std::to_string(a.width) + "x" + std::to_string(a.height));
            const ImageView va{a.width, a.height, a.rgba.data()}, vb{b.width, b.height, b.rgba.data()};
            MetricsOptions mo;
            mo.ssim_mode = o->ssim == "rgb" ? SsimMode::PerChannel : SsimMode::Luminance;
            if (!o->background.empty()) {
              for (int c : o->background)
                if (c < 0 || c > 255) throw Error("--background", "components must be in 0..255");
              mo.background = glm::u8vec3(o->background[0], o->background[1], o->background[2]);
            }
            std::vector<std::uint8_t> mask;
            if (!o->mask.empty()) {
              const Image m = read_png(o->mask);
              if (m.width != a.width || m.height != a.height)
                throw Error(o->mask, "mask size does not match the images");
              mask = mask_from_image({m.width, m.height, m.rgba.data()});
            } else {
              mask = foreground_union(va, vb, mo.background);
            }
            mo.mask = &mask;
            const ImageMetrics r = compare_images(va, vb, mo);
            if (r.pixels == 0) throw Error("compare", "no foreground pixels (both images are all background)");
            if (!o->diff.empty()) {
              Image d(a.width, a.height, glm::u8vec4(0, 0, 0, 255));
              for (std::size_t i = 0; i < mask.size(); ++i)
                if (mask[i])
                  for (int c = 0; c < 3; ++c)
                    d.rgba[i][c] = std::uint8_t(std::min(255, 4 * std::abs(int(a.rgba[i][c]) - int(b.rgba[i][c]))));
              write_png(o->diff, d);
            }
            char psnr[32] = "inf";
            if (!std::isinf(r.psnr)) std::snprintf(psnr, sizeof psnr, "%.2f", r.psnr);
            if (o->json) {
              std::printf("{\"psnr\":%s,\"ssim\":%.6f,\"mse\":%.6f,\"max_abs\":%.0f,\"pixels\":%zu,\"total_pixels\":%zu}\n",
                          std::isinf(r.psnr) ? "null" : psnr, r.ssim, r.mse, r.max_abs, r.pixels, mask.size());
            } else {
              std::printf("PSNR %s dB  SSIM %.4f  (%zu foreground pixels of %zu; MSE %.3f, max difference %.0f)\n", psnr,
                          r.ssim, r.pixels, mask.size(), r.mse, r.max_abs);
            }
          }};
}

}  // namespace vos::cmd
