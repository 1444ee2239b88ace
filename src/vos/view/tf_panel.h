#pragma once
// The TF editor widget (Dear ImGui): draws a TfEditor and turns mouse input into its edits.
//
//   opacity canvas   the histogram (log scale, grey) behind the area under the opacity curve,
//                    filled with the TF's colours; the curve itself (VTK midpoint/sharpness
//                    shaping included, since it is drawn from opacity_at) and its points
//   colour bar       the colour map over the same intensity axis, its points as markers below
//   position canvas  (position / product modes) the position-opacity curve over t ∈ [0, 1]
// Mouse: left-click a point to select and drag it; left-click elsewhere on a curve to add a
// point there (and drag it); right-click a point to remove it (the last point of a curve
// stays). The selected point's numbers (x, alpha, colour, midpoint, sharpness) can be typed
// below. Every change goes through TfEditor, whose revision tells the viewer to recompose.
#include <cstddef>
#include <optional>

#include "vos/view/tf_editor.h"
#include "vos/view/value_histogram.h"

namespace vos {

struct TfPanelState {
  TfCurve curve = TfCurve::Opacity;  // of the selected point
  std::optional<std::size_t> selected;
  bool dragging = false;
};

// Draws the widget at the current ImGui cursor, `width` pixels wide. Returns true while the
// user drags a point (the viewer treats that as "moving", like a camera drag).
bool draw_tf_editor(TfEditor& editor, const ValueHistogram& histogram, TfPanelState& state, float width);

}  // namespace vos
