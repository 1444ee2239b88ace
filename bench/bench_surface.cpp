// bench_surface: iso-surface extraction speed, ours against VTK's vtkFlyingEdges3D.
//
//   bench_surface FILE --iso V [--threads N] [--runs 7] [--inside above|below] [--close-boundary]
//                 [--normals sobel|central] [--default-malloc]
//
// Steady state means no page faults for either side: by default the bench raises glibc's
// mmap and trim thresholds (mallopt), so that VTK's per-run output arrays are recycled from
// the heap instead of being unmapped and faulted in again every run (which made VTK ~5×
// slower here and would flatter us: our extractor reuses its buffers anyway).
// --default-malloc keeps glibc's defaults. GLIBC_TUNABLES=glibc.malloc.hugetlb=1 (transparent
// huge pages for malloc) is the other setting worth measuring on these VMs.
//
// FILE is any volume read_volume() understands; a bare name is also looked up in
// ../shared/data (e.g. stent_128x128x256_uint8.raw.gz). Prints, for our extractor, the cold
// (first) run and the median of 2×--runs steady-state runs (workspace and output reused, as
// a caller re-extracting would), with normals; build_topology() (vertex→triangle CSR and the
// edge list) is timed separately and as a sum. When built with VOS_HAVE_VTK
// (-DVOS_WITH_VTK=ON) it also runs vtkFlyingEdges3D (ComputeNormals on, ComputeScalars off —
// we output no scalars — same iso, same thread count through vtkSMPTools' TBB backend) on the
// same voxels in the same process, and prints the ratios ours/VTK. Our extractor also runs
// with the other normal gradient (central differences when --normals is sobel, the default,
// and the reverse) in the same rounds, so the cost of the normals is a ratio from one run.
// The last line is JSON.
#include <algorithm>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <string>
#include <vector>

#if defined(__GLIBC__) || defined(__linux__)
#include <malloc.h>
#endif

#include "bench_util.h"
#include "vos/core/error.h"
#include "vos/core/parallel.h"
#include "vos/io/read_volume.h"
#include "vos/surface/iso_surface.h"
#include "vos/surface/mesh_topology.h"

#ifdef VOS_HAVE_VTK
#include <vtkFloatArray.h>
#include <vtkFlyingEdges3D.h>
#include <vtkImageData.h>
#include <vtkNew.h>
#include <vtkPointData.h>
#include <vtkPolyData.h>
#include <vtkShortArray.h>
#include <vtkUnsignedCharArray.h>
#include <vtkUnsignedShortArray.h>
// VTK 9.1's vtkSMPTools.h does not compile as C++20 (constructors declared with a
// template-id), so the three static members used here are declared instead (same
// signatures and mangled names as in libvtkCommonCore). The thread count is also bounded by
// vos::ThreadLimit (a process-wide tbb::global_control), which VTK's TBB backend obeys.
class vtkSMPTools {
public:
  static void Initialize(int numThreads);
  static const char* GetBackend();
  static int GetEstimatedNumberOfThreads();
};
#endif

namespace {

[[noreturn]] void usage() {
  std::fprintf(stderr,
               "usage: bench_surface FILE --iso V [--threads N] [--runs 7] [--inside above|below] "
               "[--close-boundary] [--normals sobel|central] [--default-malloc]\n");
  std::exit(2);
}

#ifdef VOS_HAVE_VTK
// Copies the voxels into a vtkImageData of the same scalar type, spacing and origin.
vtkNew<vtkImageData> to_vtk(const vos::Volume& v) {
  vtkNew<vtkImageData> img;
  const glm::ivec3 d = v.dims();
  img->SetDimensions(d.x, d.y, d.z);
  img->SetSpacing(v.spacing().x, v.spacing().y, v.spacing().z);
  img->SetOrigin(v.origin().x, v.origin().y, v.origin().z);
  vtkSmartPointer<vtkDataArray> arr;
  switch (v.type()) {
    case vos::VoxelType::UInt8: arr = vtkSmartPointer<vtkUnsignedCharArray>::New(); break;
    case vos::VoxelType::Int16: arr = vtkSmartPointer<vtkShortArray>::New(); break;
    case vos::VoxelType::UInt16: arr = vtkSmartPointer<vtkUnsignedShortArray>::New(); break;
    case vos::VoxelType::Float32: arr = vtkSmartPointer<vtkFloatArray>::New(); break;
  }
  arr->SetNumberOfComponents(1);
  arr->SetNumberOfTuples(vtkIdType(v.voxel_count()));
  std::memcpy(arr->GetVoidPointer(0), v.bytes().data(), v.byte_size());
  arr->SetName("scalars");
  img->GetPointData()->SetScalars(arr);
  return img;
}
#endif

}  // namespace

int main(int argc, char** argv) {
  std::string file;
  double iso = 0;
  bool have_iso = false;
  int threads = 0, runs = 7;
  bool default_malloc = false;
  vos::IsoSurfaceOptions opt;
  for (int i = 1; i < argc; ++i) {
    const std::string a = argv[i];
    auto next = [&]() -> std::string {
      if (i + 1 >= argc) usage();
      return argv[++i];
    };
    if (a == "--iso") iso = std::atof(next().c_str()), have_iso = true;
    else if (a == "--threads") threads = std::atoi(next().c_str());
    else if (a == "--runs") runs = std::max(5, std::atoi(next().c_str()));
    else if (a == "--inside") opt.inside_above = next() != "below";
    else if (a == "--close-boundary") opt.close_boundary = true;
    else if (a == "--normals") {
      const std::string n = next();
      if (n != "sobel" && n != "central") usage();
      opt.normals = n == "sobel" ? vos::NormalGradient::Sobel : vos::NormalGradient::Central;
    } else if (a == "--default-malloc") default_malloc = true;
    else if (a == "-h" || a == "--help") usage();
    else if (!a.empty() && a[0] == '-') usage();
    else file = a;
  }
  if (file.empty() || !have_iso) usage();
#ifdef M_MMAP_THRESHOLD
  if (!default_malloc) {
    mallopt(M_MMAP_THRESHOLD, 1 << 30);
    mallopt(M_TRIM_THRESHOLD, 1 << 30);
  }
#endif
  opt.iso = iso;
  try {
    if (!std::filesystem::exists(file) && std::filesystem::exists(vos::bench::shared_data_dir() / file))
      file = (vos::bench::shared_data_dir() / file).string();
    vos::ThreadLimit limit(threads);
    threads = limit.threads();
    const double t_load = vos::bench::now_ms();
    const vos::Volume vol = vos::read_volume(file);
    const double load_ms = vos::bench::now_ms() - t_load;
    const std::string name = std::filesystem::path(file).filename().string();

    vos::IsoSurfaceWorkspace ws;
    vos::Mesh mesh;
    vos::IsoSurfaceTiming last;
    vos::MeshTopology topo;
    auto run_ours = [&] { vos::iso_surface(vol, opt, ws, mesh, &last); };
    vos::IsoSurfaceOptions other_opt = opt;
    other_opt.normals =
        opt.normals == vos::NormalGradient::Sobel ? vos::NormalGradient::Central : vos::NormalGradient::Sobel;
    vos::Mesh other_mesh;
    vos::IsoSurfaceTiming other_last;
    auto run_other = [&] { vos::iso_surface(vol, other_opt, ws, other_mesh, &other_last); };
    auto normals_name = [](vos::NormalGradient n) { return n == vos::NormalGradient::Sobel ? "sobel" : "central"; };
    auto run_topo = [&] { vos::build_topology(mesh, topo); };
#ifdef VOS_HAVE_VTK
    vtkSMPTools::Initialize(threads);
    vtkNew<vtkImageData> img = to_vtk(vol);
    vtkNew<vtkFlyingEdges3D> fe;
    fe->SetInputData(img);
    fe->SetValue(0, (iso - vol.intercept()) / vol.slope());
    fe->ComputeNormalsOn();
    fe->ComputeGradientsOff();
    fe->ComputeScalarsOff();
    auto run_vtk = [&] {
      fe->Modified();
      fe->Update();
    };
#endif
    // Cold runs first; then the steady-state runs in blocks (ours ×runs, topology ×runs, VTK
    // ×runs), the whole sequence twice, medians over both rounds. Blocks keep each library's
    // allocator pattern as in a loop of its own (interleaving single runs made VTK's output
    // allocations fault in fresh pages every time); two rounds spread a load change on a
    // shared machine over both sides.
    std::vector<double> t_ours, t_other, t_topo, t_vtk;
    auto timed = [](const auto& f) {
      const double t0 = vos::bench::now_ms();
      f();
      return vos::bench::now_ms() - t0;
    };
    const double cold_ours = timed(run_ours);
    if (mesh.empty()) throw vos::Error(file, "the iso value gives an empty surface");
    const double cold_topo = timed(run_topo);
    const double cold_other = timed(run_other);
#ifdef VOS_HAVE_VTK
    const double cold_vtk = timed(run_vtk);
#endif
    for (int round = 0; round < 2; ++round) {
      for (int r = 0; r < runs; ++r) t_ours.push_back(timed(run_ours));
      for (int r = 0; r < runs; ++r) t_topo.push_back(timed(run_topo));
      for (int r = 0; r < runs; ++r) t_other.push_back(timed(run_other));
#ifdef VOS_HAVE_VTK
      for (int r = 0; r < runs; ++r) t_vtk.push_back(timed(run_vtk));
#endif
    }
    auto stats = [](std::vector<double> v, double cold) {
      vos::bench::Timing t;
      t.first_ms = cold;
      vos::bench::summarize(v, t);
      return t;
    };
    const vos::bench::Timing ours = stats(t_ours, cold_ours), adj = stats(t_topo, cold_topo),
                             other = stats(t_other, cold_other);
    std::printf("bench_surface  %s  %dx%dx%d %s  iso %g  threads %d\n", name.c_str(), vol.dims().x, vol.dims().y,
                vol.dims().z, std::string(vos::to_string(vol.type())).c_str(), iso, threads);
    std::printf("load %.1f ms   malloc: %s\n", load_ms, default_malloc ? "glibc defaults" : "no unmap/trim (mallopt)");
    std::printf("%-28s %10s %10s %10s\n", "", "cold ms", "median ms", "min ms");
    const std::string ours_label = std::string("vos iso_surface (") + normals_name(opt.normals) + ")";
    const std::string other_label = std::string("vos iso_surface (") + normals_name(other_opt.normals) + ")";
    std::printf("%-28s %10.2f %10.2f %10.2f\n", ours_label.c_str(), ours.first_ms, ours.median_ms, ours.min_ms);
    std::printf("%-28s %10.2f %10.2f %10.2f   (ratio %s/%s %.3f, vertices+normals pass %.2f ms)\n", other_label.c_str(),
                other.first_ms, other.median_ms, other.min_ms, normals_name(opt.normals),
                normals_name(other_opt.normals), ours.median_ms / other.median_ms, other_last.vertices_ms);
    std::printf("%-28s %10.2f %10.2f %10.2f\n", "vos build_topology", adj.first_ms, adj.median_ms, adj.min_ms);
    std::printf("  last run: classify %.2f  count %.2f  vertices+normals %.2f  triangles %.2f\n", last.classify_ms,
                last.count_ms, last.vertices_ms, last.triangles_ms);
    std::printf("  vertices %zu  triangles %zu  edges %zu\n", mesh.vertex_count(), mesh.triangle_count(),
                topo.edge_count());

    double vtk_ms = 0, vtk_cold = 0;
    [[maybe_unused]] long long vtk_points = 0;
    long long vtk_tris = 0;
#ifdef VOS_HAVE_VTK
    const vos::bench::Timing vt = stats(t_vtk, cold_vtk);
    vtk_ms = vt.median_ms;
    vtk_cold = vt.first_ms;
    vtk_points = fe->GetOutput()->GetNumberOfPoints();
    vtk_tris = fe->GetOutput()->GetNumberOfPolys();
    std::printf("%-28s %10.2f %10.2f %10.2f\n", "vtkFlyingEdges3D (+normals)", vt.first_ms, vt.median_ms, vt.min_ms);
    std::printf("  VTK (backend %s, %d threads): points %lld  triangles %lld\n", vtkSMPTools::GetBackend(),
                vtkSMPTools::GetEstimatedNumberOfThreads(), vtk_points, vtk_tris);
    std::printf("ratio ours/VTK: extract %.3f   extract+topology %.3f   (cold runs: %.3f)\n", ours.median_ms / vtk_ms,
                (ours.median_ms + adj.median_ms) / vtk_ms, ours.first_ms / vtk_cold);
#endif
    std::printf(
        "{\"bench\":\"surface\",\"file\":\"%s\",\"iso\":%g,\"threads\":%d,\"runs\":%d,\"vertices\":%zu,"
        "\"triangles\":%zu,\"ms\":%.3f,\"cold_ms\":%.3f,\"topology_ms\":%.3f,\"classify_ms\":%.3f,"
        "\"count_ms\":%.3f,\"vertices_ms\":%.3f,\"triangles_ms\":%.3f,\"vtk_ms\":%.3f,\"vtk_cold_ms\":%.3f,"
        "\"vtk_triangles\":%lld,\"ratio\":%.4f,\"ratio_with_topology\":%.4f,\"default_malloc\":%s,"
        "\"normals\":\"%s\",\"other_normals_ms\":%.3f}\n",
        name.c_str(), iso, threads, runs, mesh.vertex_count(), mesh.triangle_count(), ours.median_ms, ours.first_ms,
        adj.median_ms, last.classify_ms, last.count_ms, last.vertices_ms, last.triangles_ms, vtk_ms, vtk_cold, vtk_tris,
        vtk_ms > 0 ? ours.median_ms / vtk_ms : 0.0, vtk_ms > 0 ? (ours.median_ms + adj.median_ms) / vtk_ms : 0.0,
        default_malloc ? "true" : "false", normals_name(opt.normals), other.median_ms);
  } catch (const vos::Error& e) {
    std::fprintf(stderr, "bench_surface: %s\n", e.what());
    return 1;
  }
  return 0;
}
