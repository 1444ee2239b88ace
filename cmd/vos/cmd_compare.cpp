// vos compare — PSNR and SSIM of two images over the foreground (quality/metrics.h: both
// metrics written here; SSIM after Wang et al. 2004, 11×11 Gaussian window σ = 1.5, on Rec. 601
// luminance by default).
//
//   vos compare a.png b.png [--mask m.png] [--background R,G,B] [--ssim luma|rgb] [--diff d.png] [--json]
//
// Foreground: pixels that are foreground in either image — alpha > 0 where an image carries
// alpha, else RGB different from the background colour (--background in 0..255, default each
// image's top-left pixel) — or the pixels set in --mask (max(R,G,B) ≥ 128 and alpha > 0).
// --background has the syntax of every other command's (R,G,B[,A] in [0,1], alpha ignored
// here); three whole numbers of which one is above 1 are read as 0..255, as vos compare took
// them before (so 255,255,255 is white, and so is 1,1,1). Its default differs from the other
// commands' (docs/cli.md): the top-left pixel of each image, since an image may come from
// anywhere.
// Colours compared: an image that carries alpha (a pixel with alpha < 255) is first drawn over
// the --background colour (default black, the background vos render, reference and dvr draw on),
// as a viewer shows it: straight colours of translucent pixels would score a faint pixel and an
// opaque one of the same colour as equal. Opaque images are compared as they are.
// --diff writes |a − b| per channel ×4 over the mask (opaque black elsewhere).
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <memory>
#include <string>
#include <vector>

#include "commands.h"
#include "outputs.h"
#include "param_flags.h"
#include "vos/core/error.h"
#include "vos/quality/metrics.h"
#include "vos/render/png.h"
#include "vos/render/render_params.h"

namespace vos::cmd {
namespace {

// R,G,B[,A] in [0,1] like every command; the old 0..255 form when a whole number exceeds 1.
glm::u8vec3 parse_compare_background(const std::string& text) {
  std::vector<long> whole;
  bool integers = true;
  for (std::size_t i = 0; i <= text.size();) {
    const std::size_t j = std::min(text.find(',', i), text.size());
    const std::string item = text.substr(i, j - i);
    char* end = nullptr;
    const long v = std::strtol(item.c_str(), &end, 10);
    if (item.empty() || *end != '\0') integers = false;
    whole.push_back(v);
    i = j + 1;
  }
  const bool eight_bit =
      integers && whole.size() == 3 && std::any_of(whole.begin(), whole.end(), [](long v) { return v > 1; });
  if (eight_bit) {
    for (long v : whole)
      if (v < 0 || v > 255) throw ParamError("background", "0..255 components must be in 0..255, got '" + text + "'");
    return glm::u8vec3(std::uint8_t(whole[0]), std::uint8_t(whole[1]), std::uint8_t(whole[2]));
  }
  const glm::vec4 c = parse_rgba(text, "background");
  auto to8 = [](float x) { return std::uint8_t(std::lround(x * 255.0f)); };
  return glm::u8vec3(to8(c.x), to8(c.y), to8(c.z));
}

// `im` drawn over `bg` (straight alpha, rounded to nearest), or `im` itself when opaque.
Image over_background(const Image& im, glm::u8vec3 bg) {
  if (std::all_of(im.rgba.begin(), im.rgba.end(), [](glm::u8vec4 p) { return p.w == 255; })) return im;
  Image out = im;
  for (glm::u8vec4& p : out.rgba) {
    for (int c = 0; c < 3; ++c) p[c] = std::uint8_t((int(p[c]) * int(p.w) + int(bg[c]) * (255 - int(p.w)) + 127) / 255);
    p.w = 255;
  }
  return out;
}

}  // namespace

Command add_compare_command(CLI::App& app) {
  auto* sub = app.add_subcommand("compare", "PSNR and SSIM of two PNG images over the foreground");
  struct Opts {
    std::string a, b, mask, diff, ssim = "luma", background;
    bool json = false;
  };
  auto o = std::make_shared<Opts>();
  sub->add_option("a", o->a, "First image (the reference)")->required();
  sub->add_option("b", o->b, "Second image")->required();
  sub->add_option("--mask", o->mask, "Mask PNG: compare only where max(R,G,B) >= 128 and alpha > 0");
  sub->add_option("--background", o->background,
                  "Background colour, R,G,B[,A] in [0,1] (or 0..255): what tells an opaque image's foreground, and "
                  "what an image with alpha is drawn over before comparing (default: each opaque image's top-left "
                  "pixel; black under an image with alpha)")
      ->type_name("R,G,B[,A]");
  sub->add_option("--ssim", o->ssim, "SSIM on luma (Rec. 601 luminance) or rgb (mean of the channels)")
      ->check(CLI::IsMember({"luma", "rgb"}))
      ->capture_default_str();
  sub->add_option("--diff", o->diff, "Write |a-b| x4 over the foreground to this PNG");
  sub->add_flag("--json", o->json, "Print one JSON object instead of text");

  return {sub, [o] {
            if (!o->diff.empty()) check_output(o->diff, {o->a, o->b, o->mask});
            const Image ra = read_png(o->a), rb = read_png(o->b);
            if (ra.width != rb.width || ra.height != rb.height)
              throw Error(o->b, "is " + std::to_string(rb.width) + "x" + std::to_string(rb.height) + ", " + o->a +
                                    " is " + std::to_string(ra.width) + "x" + std::to_string(ra.height));
            MetricsOptions mo;
            mo.ssim_mode = o->ssim == "rgb" ? SsimMode::PerChannel : SsimMode::Luminance;
            if (!o->background.empty()) mo.background = parse_compare_background(o->background);
            // The foreground from the images as read (alpha is coverage), the colours as shown.
            const ImageView ua{ra.width, ra.height, ra.rgba.data()}, ub{rb.width, rb.height, rb.rgba.data()};
            const glm::u8vec3 shown_on = mo.background.value_or(glm::u8vec3(0));
            const Image a = over_background(ra, shown_on), b = over_background(rb, shown_on);
            const ImageView va{a.width, a.height, a.rgba.data()}, vb{b.width, b.height, b.rgba.data()};
            std::vector<std::uint8_t> mask;
            if (!o->mask.empty()) {
              const Image m = read_png(o->mask);
              if (m.width != a.width || m.height != a.height)
                throw Error(o->mask, "mask size does not match the images");
              mask = mask_from_image({m.width, m.height, m.rgba.data()});
            } else {
              mask = foreground_union(ua, ub, mo.background);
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
              std::printf(
                  "{\"psnr\":%s,\"ssim\":%.6f,\"mse\":%.6f,\"max_abs\":%.0f,\"pixels\":%zu,\"total_pixels\":%zu}\n",
                  std::isinf(r.psnr) ? "null" : psnr, r.ssim, r.mse, r.max_abs, r.pixels, mask.size());
            } else {
              std::printf("PSNR %s dB  SSIM %.4f  (%zu foreground pixels of %zu; MSE %.3f, max difference %.0f)\n",
                          psnr, r.ssim, r.pixels, mask.size(), r.mse, r.max_abs);
            }
          }};
}

}  // namespace vos::cmd
