// vos surface FILE --iso V [-o out.ply|.obj|.glb|.gltf] [--inside above|below] [--largest-component]
//                          [--close-boundary]
// Extracts the iso-surface and reports what it is — vertices, triangles, connected
// components, whether it is a closed 2-manifold, its Euler characteristic — and where the time
// went (load, the extraction passes, components, topology, PLY write). An iso value that gives
// no surface is an error naming the input and the value range; no file is written then.
#include <chrono>
#include <cstdio>
#include <memory>
#include <string>

#include "cli_util.h"
#include "commands.h"
#include "vos/core/error.h"
#include "vos/core/parallel.h"
#include "vos/surface/components.h"
#include "vos/surface/iso_surface.h"
#include "vos/surface/mesh_topology.h"
#include "vos/exchange/write_mesh.h"

namespace vos::cmd {
namespace {

struct SurfaceArgs {
  std::string input;
  std::shared_ptr<RawFlags> raw;
  double iso = 0.0;
  std::string output;
  std::string inside = "above";
  bool largest = false;
  bool close_boundary = false;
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
  opt.largest_component = a.largest;
  opt.close_boundary = a.close_boundary;
  IsoSurfaceTiming tm;
  IsoSurfaceWorkspace ws;
  Mesh m;
  iso_surface(v, opt, ws, m, &tm);
  if (m.empty()) {
    const ValueRange r = v.range();
    char msg[200];
    std::snprintf(msg, sizeof msg, "no surface at iso %g (values range %g .. %g); choose an iso value inside the range",
                  a.iso, r.min, r.max);
    throw Error(a.input, msg);
  }

  t = clock::now();
  const MeshComponents comps = label_components(m);
  const double label_ms = ms_since(t);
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
  std::printf("components  %u%s\n", comps.count, a.largest ? " (largest component kept)" : "");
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
  if (a.largest) std::printf("  largest component   %9.2f\n", tm.components_ms);
  std::printf("  label components    %9.2f\n", label_ms);
  std::printf("  topology + check    %9.2f\n", topo_ms);
  if (!a.output.empty()) std::printf("  write %-13s %9.2f\n", std::string(to_string(mesh_format_for(a.output))).c_str(), write_ms);
  std::printf("  total               %9.2f\n", ms_since(t_all));
}

}  // namespace

Command add_surface_command(CLI::App& app) {
  auto* sub = app.add_subcommand("surface", "Extract an iso-surface: counts, topology, timings, optional PLY");
  auto args = std::make_shared<SurfaceArgs>();
  add_input_argument(sub, args->input);
  args->raw = add_raw_options(sub);
  sub->add_option("--iso", args->iso, "Iso value in real units (on integer data prefer x.5, e.g. 59.5)")->required();
  sub->add_option("-o,--output", args->output,
                  "Write the surface (positions, normals) as .ply, .obj, .glb or .gltf, by the extension");
  sub->add_option("--inside", args->inside, "Which side is inside: above (default; CT tissue) or below")
      ->check(CLI::IsMember({"above", "below"}));
  sub->add_flag("--largest-component", args->largest, "Keep only the largest connected component (drops specks)");
  sub->add_flag("--close-boundary", args->close_boundary,
                "Treat outside the volume as outside, so surfaces cut by the volume border are closed");
  return {sub, [args] { run_surface(*args); }};
}

}  // namespace vos::cmd
