#pragma once
// Offscreen render targets for SurfaceRenderer::render(): an RGBA8 + depth24 framebuffer of
// the image size, drawn into directly at 1 sample or, with MSAA, used as the resolve target
// of a multisampled one (glBlitNamedFramebuffer), and read back top row first.
// The targets of the last two sample counts are kept, so a caller alternating between sample
// counts (a viewer toggling MSAA, the benchmark) does not reallocate every frame; a size
// change reallocates.
#include <vector>

#include "vos/render/gl_object.h"
#include "vos/render/png.h"

namespace vos {

class OffscreenTargets {
public:
  // Makes the targets for a w × h frame with `samples` (clamped to 1..max_samples) current:
  // draw_framebuffer() is where to draw. Throws vos::Error for sizes above the GL limit or an
  // incomplete framebuffer.
  void prepare(int w, int h, int samples, int max_samples);
  GLuint draw_framebuffer() const;
  // After drawing: resolves the multisampled target (if any) into the single-sample one.
  void resolve();
  // The last prepared-and-resolved frame as an Image (top row first).
  Image read_back() const;
  bool ready() const { return bool(single_.fbo) && width_ > 0; }

private:
  struct Target {
    int w = 0, h = 0, samples = 0;
    GlFramebuffer fbo;
    GlRenderbuffer color, depth;
  };
  static Target make(int w, int h, int samples);

  Target single_;
  std::vector<Target> msaa_;  // most recently used last
  int msaa_index_ = -1;       // the current frame's multisampled target, -1: none
  int width_ = 0, height_ = 0;
};

}  // namespace vos
