#pragma once
// RenderOptions: how SurfaceRenderer (and render_image) turn a VoS model into a picture.
//
//   mode       VoS: each vertex shows the colour of its observation line that best matches
//              the direction to the viewer (paper §3.2). Surface: a plain shaded iso-surface
//              in surface_color, no volume information (the paper's Figure 4(b)).
//   selection  Nearest: the line r_i with the largest r_i·r_o (the paper).
//              Blend (beyond the paper): bilinear interpolation over the (cone angle, azimuth)
//              grid the lines form — the 2 cones bracketing the viewing angle × the 2 lines
//              of each bracketing its azimuth, blending to the mean of the innermost cone at
//              the normal itself — so the colour is a continuous function of the viewing
//              direction, equals line i's colour when viewed exactly along line i, and costs
//              at most 4 colour fetches (line_selection.h). Needs the layout of
//              make_observation_lines(); any other line table falls back to Soft.
//              Soft (beyond the paper): a normalised soft-max over all lines,
//              w_i ∝ exp(κ(r_i·r_o − max_j r_j·r_o)) minus a 1e-3 floor; also continuous, works
//              for any line table, but tests every line and over-smooths (measured: ~0.1–0.2 dB
//              below Blend on the stent at 8×8, and slower).
//   face       Average: a face is drawn in the mean of its three vertex colours (the paper).
//              Smooth: vertex colours are interpolated across the face (Gouraud).
//   shading    VoS mode: multiply the VoS colour by a Lambert term and add a Blinn-Phong
//              highlight from one head light (the paper's "light effects on the surface").
//              Surface mode is always shaded (otherwise it would be a flat silhouette).
#include <glm/glm.hpp>

namespace vos {

enum class RenderMode { VoS, Surface };
enum class LineSelection { Nearest, Blend, Soft };
enum class FaceColoring { Average, Smooth };

// Head-light Blinn-Phong; the light sits at the eye, so L = V = H = r_o.
//   colour = base·(ambient + diffuse·max(n·r_o, 0)) + specular·max(n·r_o, 0)^shininess
struct ShadingParams {
  float ambient = 0.25f;
  float diffuse = 0.75f;
  float specular = 0.2f;
  float shininess = 32.0f;
};

struct RenderOptions {
  RenderMode mode = RenderMode::VoS;
  // Defaults decided from the pictures and the scores against the volume rendering (issue
  // #10; docs/results.md, "Line selection and face colour"): blend selection and smooth faces
  // score higher than the paper's nearest line and face average on all six shared scans
  // (+0.95 to +2.23 dB, SSIM +0.013 to +0.090 together), and blending removes the bands that
  // nearest selection draws where the chosen cone changes (concentric around the point
  // facing the viewer) along with the ragged edges of inner structures. The paper's choices
  // stay available (--select nearest --face average).
  LineSelection selection = LineSelection::Blend;
  FaceColoring face = FaceColoring::Smooth;
  bool shading = false;
  ShadingParams light;
  // κ of the Soft selection; 0 picks default_soft_sharpness(lines) (line_selection.h).
  float blend_sharpness = 0.0f;
  glm::vec3 surface_color{0.85f, 0.85f, 0.85f};  // Surface mode
  glm::vec4 background{0.0f, 0.0f, 0.0f, 1.0f};  // straight RGBA, 0..1
  int samples = 4;                               // MSAA samples (1 = off)
};

}  // namespace vos
