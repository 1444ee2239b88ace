// TF editor widget (see tf_panel.h).
#include "vos/view/tf_panel.h"

#include <imgui.h>

#include <algorithm>
#include <cmath>
#include <cstdio>

namespace vos {
namespace {

ImU32 rgba(glm::vec3 c, float a = 1.0f) { return ImGui::ColorConvertFloat4ToU32(ImVec4(c.x, c.y, c.z, a)); }

struct Canvas {
  ImVec2 p0, p1;
  float w() const { return p1.x - p0.x; }
  float h() const { return p1.y - p0.y; }
  ImVec2 at(double u, double v) const { return ImVec2(p0.x + float(u) * w(), p1.y - float(v) * h()); }
  double u_of(float x) const { return std::clamp(double(x - p0.x) / double(w()), 0.0, 1.0); }
  double v_of(float y) const { return std::clamp(double(p1.y - y) / double(h()), 0.0, 1.0); }
};

// Mouse handling shared by the three curves: select / drag / add / remove.
void interact(TfEditor& e, TfCurve curve, const Canvas& c, TfPanelState& st, bool hovered) {
  const ImGuiIO& io = ImGui::GetIO();
  const double u = c.u_of(io.MousePos.x), v = c.v_of(io.MousePos.y);
  const double ru = 6.0 / double(c.w()), rv = 6.0 / double(c.h());
  if (hovered && ImGui::IsMouseClicked(ImGuiMouseButton_Left)) {
    std::optional<std::size_t> hit = e.hit(curve, u, v, ru, rv);
    if (!hit) hit = e.add_point(curve, e.from_unit(curve, u), float(v));
    st.curve = curve;
    st.selected = hit;
    st.dragging = true;
  }
  if (hovered && ImGui::IsMouseClicked(ImGuiMouseButton_Right)) {
    if (const auto hit = e.hit(curve, u, v, ru, rv)) {
      if (e.remove_point(curve, *hit) && st.curve == curve) st.selected.reset();
    }
  }
  if (st.dragging && st.curve == curve && st.selected) {
    if (ImGui::IsMouseDown(ImGuiMouseButton_Left)) {
      if (io.MouseDelta.x != 0.0f || io.MouseDelta.y != 0.0f)
        e.move_point(curve, *st.selected, e.from_unit(curve, u), float(v));
    } else {
      st.dragging = false;
    }
  }
}

void draw_curve(ImDrawList* dl, const TfEditor& e, TfCurve curve, const Canvas& c, const TfPanelState& st,
                const ValueHistogram* hist) {
  const TransferFunction& tf = e.tf();
  dl->AddRectFilled(c.p0, c.p1, IM_COL32(24, 24, 28, 255));
  const int columns = std::max(2, int(c.w()));
  // Histogram bins mapped onto the axis.
  if (hist && !hist->counts.empty()) {
    const auto heights = hist->log_heights();
    const double bw = (hist->hi - hist->lo) / double(heights.size());
    for (std::size_t i = 0; i < heights.size(); ++i) {
      const double u0 = e.to_unit(curve, hist->lo + double(i) * bw),
                   u1 = e.to_unit(curve, hist->lo + double(i + 1) * bw);
      if (heights[i] <= 0.0f || u1 < 0.0 || u0 > 1.0) continue;
      dl->AddRectFilled(c.at(std::max(u0, 0.0), heights[i]), c.at(std::min(u1, 1.0), 0.0), IM_COL32(90, 90, 96, 255));
    }
  }
  // Area under the curve in the TF colour (intensity axis), the curve on top.
  ImVec2 prev;
  for (int i = 0; i < columns; ++i) {
    const double u = (double(i) + 0.5) / double(columns);
    const double x = e.from_unit(curve, u);
    const float a = curve == TfCurve::Position ? tf.position_opacity_at(x) : tf.opacity_at(x);
    const ImVec2 top = c.at(u, a);
    if (curve == TfCurve::Opacity)
      dl->AddRectFilled(ImVec2(c.p0.x + float(i), top.y), ImVec2(c.p0.x + float(i + 1), c.p1.y),
                        rgba(tf.color_at(x), 0.55f));
    if (i > 0) dl->AddLine(prev, top, IM_COL32(240, 240, 240, 255), 1.5f);
    prev = top;
  }
  for (std::size_t i = 0; i < e.point_count(curve); ++i) {
    const ImVec2 p = c.at(e.to_unit(curve, e.point_x(curve, i)), e.point_alpha(curve, i));
    const bool sel = st.curve == curve && st.selected == i;
    dl->AddCircleFilled(p, sel ? 5.5f : 4.0f, sel ? IM_COL32(255, 200, 40, 255) : IM_COL32(250, 250, 250, 255));
    dl->AddCircle(p, sel ? 5.5f : 4.0f, IM_COL32(0, 0, 0, 255));
  }
  dl->AddRect(c.p0, c.p1, IM_COL32(110, 110, 120, 255));
}

void draw_color_bar(ImDrawList* dl, const TfEditor& e, const Canvas& bar, const Canvas& markers,
                    const TfPanelState& st) {
  const TransferFunction& tf = e.tf();
  const int columns = std::max(2, int(bar.w()));
  for (int i = 0; i < columns; ++i) {
    const double x = e.from_unit(TfCurve::Color, (double(i) + 0.5) / double(columns));
    dl->AddRectFilled(ImVec2(bar.p0.x + float(i), bar.p0.y), ImVec2(bar.p0.x + float(i + 1), bar.p1.y),
                      rgba(tf.color_at(x)));
  }
  dl->AddRect(bar.p0, bar.p1, IM_COL32(110, 110, 120, 255));
  for (std::size_t i = 0; i < e.point_count(TfCurve::Color); ++i) {
    const float x = markers.at(e.to_unit(TfCurve::Color, e.point_x(TfCurve::Color, i)), 0.0).x;
    const bool sel = st.curve == TfCurve::Color && st.selected == i;
    const ImVec2 a(x, markers.p0.y), b(x - 5.0f, markers.p1.y), c(x + 5.0f, markers.p1.y);
    dl->AddTriangleFilled(a, b, c, rgba(e.point_color(i)));
    dl->AddTriangle(a, b, c, sel ? IM_COL32(255, 200, 40, 255) : IM_COL32(230, 230, 230, 255), sel ? 2.0f : 1.0f);
  }
}

void selected_point_editor(TfEditor& e, TfPanelState& st) {
  if (!st.selected || *st.selected >= e.point_count(st.curve)) {
    st.selected.reset();
    ImGui::TextDisabled("click a curve to add a point, drag to move, right-click to remove");
    return;
  }
  const std::size_t i = *st.selected;
  const TfCurve c = st.curve;
  ImGui::PushID("selected");
  double x = e.point_x(c, i);
  const char* name = c == TfCurve::Color ? "colour point" : c == TfCurve::Opacity ? "opacity point" : "position point";
  ImGui::Text("%s %zu", name, i);
  ImGui::SameLine();
  if (ImGui::SmallButton("remove") && e.remove_point(c, i)) {
    st.selected.reset();
    ImGui::PopID();
    return;
  }
  ImGui::SetNextItemWidth(120.0f);
  if (ImGui::InputDouble(c == TfCurve::Position ? "t" : "x", &x, 0.0, 0.0, "%.4g"))
    e.move_point(c, i, x, e.point_alpha(c, i));
  if (c == TfCurve::Color) {
    glm::vec3 rgb = e.point_color(i);
    if (ImGui::ColorEdit3("colour", &rgb.x, ImGuiColorEditFlags_Float)) e.set_point_color(i, rgb);
  } else {
    float a = e.point_alpha(c, i);
    ImGui::SameLine();
    ImGui::SetNextItemWidth(120.0f);
    if (ImGui::SliderFloat("alpha", &a, 0.0f, 1.0f, "%.3f")) e.move_point(c, i, e.point_x(c, i), a);
  }
  ImGui::PopID();
}

}  // namespace

bool draw_tf_editor(TfEditor& e, const ValueHistogram& hist, TfPanelState& st, float width) {
  ImDrawList* dl = ImGui::GetWindowDrawList();
  const float w = std::max(width, 64.0f);
  ImGui::PushID("tf_editor");

  ImGui::TextUnformatted("opacity by intensity (histogram: log scale)");
  Canvas op{ImGui::GetCursorScreenPos(), {}};
  op.p1 = ImVec2(op.p0.x + w, op.p0.y + 110.0f);
  ImGui::InvisibleButton("opacity", ImVec2(w, 110.0f),
                         ImGuiButtonFlags_MouseButtonLeft | ImGuiButtonFlags_MouseButtonRight);
  const bool op_hovered = ImGui::IsItemHovered();
  interact(e, TfCurve::Opacity, op, st, op_hovered);
  draw_curve(dl, e, TfCurve::Opacity, op, st, &hist);

  Canvas bar{ImGui::GetCursorScreenPos(), {}};
  bar.p1 = ImVec2(bar.p0.x + w, bar.p0.y + 16.0f);
  Canvas marks{ImVec2(bar.p0.x, bar.p1.y), ImVec2(bar.p1.x, bar.p1.y + 10.0f)};
  ImGui::InvisibleButton("colour", ImVec2(w, 26.0f),
                         ImGuiButtonFlags_MouseButtonLeft | ImGuiButtonFlags_MouseButtonRight);
  interact(e, TfCurve::Color, marks, st, ImGui::IsItemHovered());
  draw_color_bar(dl, e, bar, marks, st);
  const IntensityRange d = e.domain();
  ImGui::Text("%.6g", d.lo);
  ImGui::SameLine(std::max(0.0f, w - 60.0f));
  ImGui::Text("%.6g", d.hi);

  if (e.tf().mode != OpacityMode::Intensity) {
    ImGui::TextUnformatted("opacity by position t along the ray (0: at the surface)");
    Canvas pos{ImGui::GetCursorScreenPos(), {}};
    pos.p1 = ImVec2(pos.p0.x + w, pos.p0.y + 70.0f);
    ImGui::InvisibleButton("position", ImVec2(w, 70.0f),
                           ImGuiButtonFlags_MouseButtonLeft | ImGuiButtonFlags_MouseButtonRight);
    interact(e, TfCurve::Position, pos, st, ImGui::IsItemHovered());
    draw_curve(dl, e, TfCurve::Position, pos, st, nullptr);
  } else if (st.curve == TfCurve::Position) {
    st.selected.reset();
  }
  selected_point_editor(e, st);
  ImGui::PopID();
  return st.dragging;
}

}  // namespace vos
