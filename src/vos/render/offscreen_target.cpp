#include "vos/render/offscreen_target.h"

#include <algorithm>
#include <cstdio>
#include <string>

#include "vos/core/check.h"
#include "vos/core/error.h"

namespace vos {

OffscreenTargets::Target OffscreenTargets::make(int w, int h, int samples) {
  Target t;
  t.w = w;
  t.h = h;
  t.samples = samples;
  t.fbo = GlFramebuffer::create();
  t.color = GlRenderbuffer::create();
  t.depth = GlRenderbuffer::create();
  if (samples > 1) {
    glNamedRenderbufferStorageMultisample(t.color.get(), samples, GL_RGBA8, w, h);
    glNamedRenderbufferStorageMultisample(t.depth.get(), samples, GL_DEPTH_COMPONENT24, w, h);
  } else {
    glNamedRenderbufferStorage(t.color.get(), GL_RGBA8, w, h);
    glNamedRenderbufferStorage(t.depth.get(), GL_DEPTH_COMPONENT24, w, h);
  }
  glNamedFramebufferRenderbuffer(t.fbo.get(), GL_COLOR_ATTACHMENT0, GL_RENDERBUFFER, t.color.get());
  glNamedFramebufferRenderbuffer(t.fbo.get(), GL_DEPTH_ATTACHMENT, GL_RENDERBUFFER, t.depth.get());
  const GLenum status = glCheckNamedFramebufferStatus(t.fbo.get(), GL_FRAMEBUFFER);
  if (status != GL_FRAMEBUFFER_COMPLETE) {
    char buf[96];
    std::snprintf(buf, sizeof buf, "offscreen framebuffer %dx%d, %d samples, incomplete (0x%04X)", w, h, samples,
                  unsigned(status));
    throw Error("OpenGL", buf);
  }
  return t;
}

void OffscreenTargets::prepare(int w, int h, int samples, int max_samples) {
  if (w < 1 || h < 1)
    throw ParamError("size", "image size must be positive, got " + std::to_string(w) + "x" + std::to_string(h));
  samples = std::clamp(samples, 1, std::max(1, max_samples));
  GLint max_rb = 0;
  glGetIntegerv(GL_MAX_RENDERBUFFER_SIZE, &max_rb);
  if (w > max_rb || h > max_rb)
    throw ParamError("size", "image " + std::to_string(w) + "x" + std::to_string(h) +
                                 " exceeds the GL renderbuffer limit " + std::to_string(max_rb));
  if (single_.w != w || single_.h != h) single_ = make(w, h, 1);
  width_ = w;
  height_ = h;
  msaa_index_ = -1;
  if (samples == 1) return;
  for (std::size_t i = 0; i < msaa_.size(); ++i)
    if (msaa_[i].w == w && msaa_[i].h == h && msaa_[i].samples == samples) {
      std::rotate(msaa_.begin() + std::ptrdiff_t(i), msaa_.begin() + std::ptrdiff_t(i) + 1, msaa_.end());
      msaa_index_ = int(msaa_.size()) - 1;
      return;
    }
  if (msaa_.size() >= 2) msaa_.erase(msaa_.begin());
  msaa_.push_back(make(w, h, samples));
  msaa_index_ = int(msaa_.size()) - 1;
}

GLuint OffscreenTargets::draw_framebuffer() const {
  return msaa_index_ >= 0 ? msaa_[std::size_t(msaa_index_)].fbo.get() : single_.fbo.get();
}

void OffscreenTargets::resolve() {
  if (msaa_index_ < 0) return;
  glBlitNamedFramebuffer(msaa_[std::size_t(msaa_index_)].fbo.get(), single_.fbo.get(), 0, 0, width_, height_, 0, 0,
                         width_, height_, GL_COLOR_BUFFER_BIT, GL_NEAREST);
}

Image OffscreenTargets::read_back() const {
  VOS_CHECK(ready(), "read_back() before any offscreen frame was rendered");
  Image img;
  img.width = width_;
  img.height = height_;
  img.rgba.resize(std::size_t(width_) * std::size_t(height_));
  glBindFramebuffer(GL_READ_FRAMEBUFFER, single_.fbo.get());
  glPixelStorei(GL_PACK_ALIGNMENT, 1);
  glReadPixels(0, 0, width_, height_, GL_RGBA, GL_UNSIGNED_BYTE, img.rgba.data());
  glBindFramebuffer(GL_READ_FRAMEBUFFER, 0);
  // GL's first row is the bottom one; Image (and PNG) start at the top.
  const std::size_t row = std::size_t(width_);
  for (int y = 0; y < height_ / 2; ++y)
    std::swap_ranges(img.rgba.begin() + std::ptrdiff_t(y * row), img.rgba.begin() + std::ptrdiff_t((y + 1) * row),
                     img.rgba.begin() + std::ptrdiff_t((height_ - 1 - y) * row));
  return img;
}

}  // namespace vos
