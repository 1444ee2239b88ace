// vos surface FILE --iso V [-o out.ply|.obj|.glb|.gltf] [--inside above|below]
//                          [--largest-component | --component N] [--close-boundary]
//                          [--normals sobel|central]
// Lists the connected components of the whole surface (the ten largest: id, vertices,
// triangles, closed or not, bounding box in voxels and in mm, the volume each encloses and
// its share of the volume's box), numbered as --component N (here and in vos precompute)
// takes them, and a component that looks like a patient table or holder with the --crop that
// leaves it out (surface/component_stats.h find_support_sheets).
// Extracts the iso-surface and reports what it is — vertices, triangles, connected
// components, whether it is a closed 2-manifold, its Euler characteristic — and where the time
// went (load, the extraction passes, components, topology, mesh write; the output format
// follows its extension: exchange/mesh_format.h). An iso value that gives
// no surface is an error naming the input and the value range; no file is written then.
#include <algorithm>
#include <chrono>
#include <cstdio>
#include <memory>
#include <string>
#include <vector>

#include "cli_util.h"
#include "commands.h"
#include "vos/core/error.h"
#include "vos/core/parallel.h"
#include "vos/core/progress.h"
#include "vos/exchange/write_mesh.h"
#include "vos/surface/component_stats.h"
#include "vos/surface/components.h"
#include "vos/surface/iso_surface.h"
#include "vos/surface/mesh_topology.h"

namespace vos::cmd {
namespace {

struct SurfaceArgs {
  std::string input;
  std::shared_ptr<RawFlags> raw;
  double iso = 0.0;
  std::string output;
  std::string inside = "above";
  bool largest = false;
  std::int64_t component = -1;
  bool close_boundary = false;
  std::string normals = "sobel";
};

double ms_since(std::chrono::steady_clock::time_point t0) {
  return std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
}

void run_surface(const SurfaceArgs& a) {
  using clock = std::chrono::steady_clock;
  const auto t_all = clock::now();
  // The output's extension picks its format; an unknown one fails before any work (and never
  // gets another format's bytes).
  if (!a.output.empty()) mesh_format_for(a.output);
  auto t = clock::now();
  const Volume v = load_volume_arg(a.input, *a.raw);
  const double load_ms = ms_since(t);

  IsoSurfaceOptions opt;
  opt.iso = a.iso;
  opt.inside_above = a.inside != "below";
  opt.close_boundary = a.close_boundary;
  opt.normals = a.normals == "central" ? NormalGradient::Central : NormalGradient::Sobel;
  if (a.largest && a.component >= 0)
    throw Error("--component", "cannot be combined with --largest-component: choose one");
  IsoSurfaceTiming tm;
  IsoSurfaceWorkspace ws;
  Mesh m;
  {
    const Activity step("surface");
    iso_surface(v, opt, ws, m, &tm);
  }
  if (m.empty()) {
    const ValueRange r = v.range();
    char msg[200];
    std::snprintf(msg, sizeof msg, "no surface at iso %g (values range %g .. %g); choose an iso value inside the range",
                  a.iso, r.min, r.max);
    throw Error(a.input, msg);
  }

  // Components of the whole surface (the numbering --component uses), then the one kept.
  t = clock::now();
  const MeshComponents all = label_components(m);
  const std::vector<ComponentSummary> summary = summarize_components(m, all, v);
  const double label_ms = ms_since(t);
  t = clock::now();
  if (a.largest) keep_largest_component(m);
  if (a.component >= 0) {
    try {
      keep_component(m, std::uint32_t(std::min<std::int64_t>(a.component, 0xFFFFFFFFll)));
    } catch (const ParamError& e) {
      throw Error(a.input, "--component: " + e.problem());
    }
  }
  tm.components_ms = ms_since(t);
  t = clock::now();
  MeshTopology topo;
  build_topology(m, topo);
  const bool closed = is_closed_manifold(m, topo);
  const double topo_ms = ms_since(t);
  double write_ms = 0;
  if (!a.output.empty()) {
    t = clock::now();
    MeshWriteOptions wo;
    char iso_text[32];
    std::snprintf(iso_text, sizeof iso_text, "%g", a.iso);
    wo.comment = "vos surface " + a.input + " iso " + iso_text;
    for (char& c : wo.comment)
      if (c == '\n' || c == '\r') c = ' ';
    const Activity step("write " + a.output);
    write_mesh(a.output, m, wo);
    write_ms = ms_since(t);
  }

  const glm::ivec3 d = v.dims();
  std::printf("input       %s  %dx%dx%d %s  spacing %g %g %g\n", a.input.c_str(), d.x, d.y, d.z,
              std::string(to_string(v.type())).c_str(), v.spacing().x, v.spacing().y, v.spacing().z);
  std::printf("iso         %g (inside %s%s)\n", a.iso, opt.inside_above ? "above" : "below",
              a.close_boundary ? ", closed at the volume boundary" : "");
  std::printf("vertices    %zu\n", m.vertex_count());
  std::printf("triangles   %zu\n", m.triangle_count());
  std::printf("edges       %zu\n", topo.edge_count());
  std::printf("components  %u%s\n", all.count,
              a.largest          ? " (largest component kept)"
              : a.component >= 0 ? (" (component " + std::to_string(a.component) + " kept)").c_str()
                                 : "");
  {
    // The ten largest, by triangles (ties: lower id).
    std::vector<const ComponentSummary*> order;
    for (const auto& s : summary) order.push_back(&s);
    std::stable_sort(order.begin(), order.end(),
                     [](const ComponentSummary* x, const ComponentSummary* y) { return x->triangles > y->triangles; });
    std::printf("  %4s %10s %10s  %-6s %-26s %-44s %s\n", "id", "vertices", "triangles", "closed", "voxels x, y, z",
                "mm (LPS)", "encloses");
    const std::size_t shown = std::min<std::size_t>(order.size(), 10);
    for (std::size_t i = 0; i < shown; ++i) {
      const ComponentSummary& s = *order[i];
      char vox[96], mm[128];
      std::snprintf(vox, sizeof vox, "%d..%d, %d..%d, %d..%d", s.min_voxel.x, s.max_voxel.x, s.min_voxel.y,
                    s.max_voxel.y, s.min_voxel.z, s.max_voxel.z);
      std::snprintf(mm, sizeof mm, "(%.1f, %.1f, %.1f) .. (%.1f, %.1f, %.1f)", s.min_mm.x, s.min_mm.y, s.min_mm.z,
                    s.max_mm.x, s.max_mm.y, s.max_mm.z);
      // Closed components enclose a volume (outward normals) or a cavity (normals inward:
      // an air pocket inside tissue); an open one is cut by the volume border.
      char encl[128];
      if (!s.closed) std::snprintf(encl, sizeof encl, "open at the border (--close-boundary closes it)");
      else if (s.enclosed_mm3 >= 0)
        std::snprintf(encl, sizeof encl, "%.4g mm3 (%.2f%% of the volume)", s.enclosed_mm3, 100.0 * s.fraction);
      else std::snprintf(encl, sizeof encl, "a cavity of %.4g mm3", -s.enclosed_mm3);
      std::printf("  %4u %10zu %10zu  %-6s %-26s %-44s %s\n", s.id, s.vertices, s.triangles, s.closed ? "yes" : "no",
                  vox, mm, encl);
    }
    if (order.size() > shown) {
      std::size_t tri = 0;
      for (std::size_t i = shown; i < order.size(); ++i) tri += order[i]->triangles;
      std::printf("  ... and %zu smaller components (%zu triangles in all)\n", order.size() - shown, tri);
    }
  }
  // A table or holder beside the object (surface/component_stats.h says how it is recognised):
  // named with the crop that leaves it out, unless a component choice already does.
  if (!a.largest && a.component < 0)
    for (const SupportSheet& h : find_support_sheets(summary))
      std::printf("support     %s\n", describe_support_sheet(h, true).c_str());
  std::printf("closed      %s (boundary edges %zu, non-manifold edges %zu)\n", closed ? "yes" : "no",
              count_boundary_edges(topo), count_nonmanifold_edges(topo));
  std::printf("euler       %lld\n", euler_characteristic(m, topo));
  const Bounds b = bounds(m);
  std::printf("bounds      (%.2f, %.2f, %.2f) .. (%.2f, %.2f, %.2f) mm\n", b.min.x, b.min.y, b.min.z, b.max.x, b.max.y,
              b.max.z);
  if (!a.output.empty()) std::printf("output      %s\n", a.output.c_str());
  std::printf("timing ms   (%d threads)\n", active_threads());
  std::printf("  load                %9.2f\n", load_ms);
  std::printf("  extract             %9.2f\n", tm.total_ms - tm.components_ms);
  std::printf("    classify          %9.2f\n", tm.classify_ms);
  std::printf("    count + prefix    %9.2f\n", tm.count_ms);
  std::printf("    vertices+normals  %9.2f\n", tm.vertices_ms);
  std::printf("    triangles         %9.2f\n", tm.triangles_ms);
  if (a.largest || a.component >= 0) std::printf("  keep component      %9.2f\n", tm.components_ms);
  std::printf("  label components    %9.2f\n", label_ms);
  std::printf("  topology + check    %9.2f\n", topo_ms);
  if (!a.output.empty())
    std::printf("  write %-13s %9.2f\n", std::string(to_string(mesh_format_for(a.output))).c_str(), write_ms);
  std::printf("  total               %9.2f\n", ms_since(t_all));
}

}  // namespace

Command add_surface_command(CLI::App& app) {
  auto* sub = app.add_subcommand("surface", "Extract an iso-surface: counts, topology, timings, optional mesh file");
  auto args = std::make_shared<SurfaceArgs>();
  add_input_argument(sub, args->input);
  args->raw = add_raw_options(sub);
  sub->add_option("--iso", args->iso, "Iso value in real units (on integer data prefer x.5, e.g. 59.5)")->required();
  sub->add_option("-o,--output", args->output,
                  "Write the surface (positions, normals) as .ply, .obj, .glb or .gltf, by the extension");
  sub->add_option("--inside", args->inside, "Which side is inside: above (default; CT tissue) or below")
      ->check(CLI::IsMember({"above", "below"}));
  auto* largest =
      sub->add_flag("--largest-component", args->largest, "Keep only the largest connected component (drops specks)");
  sub->add_option("--component", args->component,
                  "Keep only connected component N, as listed (the same numbering as vos precompute --component)")
      ->check(CLI::Range(std::int64_t(0), std::int64_t(0xFFFFFFFFll)))
      ->excludes(largest);
  sub->add_flag("--close-boundary", args->close_boundary,
                "Treat outside the volume as outside, so surfaces cut by the volume border are closed");
  sub->add_option("--normals", args->normals,
                  "Vertex normals from the sobel (3x3x3, smooth) or the central difference gradient, as vos precompute")
      ->check(CLI::IsMember({"sobel", "central"}))
      ->capture_default_str();
  return {sub, [args] { run_surface(*args); }};
}

}  // namespace vos::cmd
