// bench_dvr: conventional direct volume rendering (quality/dvr.h) — our CPU ray caster against
// VTK's vtkFixedPointVolumeRayCastMapper on the shared volumes.
//
//   bench_dvr [--file NAME|PATH] [--tf PRESET|FILE] [--size 512] [--runs 5] [--step 0.5]
//             [--shading] [--no-skip] [--cell 4] [--threads N] [--no-vtk]
//
// Without --file, every shared volume of PLATFORM.md's peer table that is present in
// ../shared/data (spacings from MANIFEST.md). Per volume: 4 views (azimuth 30°, 120°, 210°,
// 300°, elevation 20°, the volume's grid box framed at zoom 1) at --size², the cold run
// (renderer construction and first frame) and the median of --runs steady-state passes over
// the 4 views, reported per frame. Transfer function: the built-in "ct-soft-tissue" preset
// for CT, "mri" for the MRI volumes, placed on the data range (compose/transfer_function.h
// preset_range_for), unless --tf is given.
// When built with VOS_HAVE_VTK (-DVOS_WITH_VTK=ON) and a display is available ($DISPLAY, e.g.
// under xvfb-run), VTK renders the same voxels with the same TF control points, sample distance
// (step × min spacing, automatic adjustment off), scalar-opacity unit distance (min spacing, our
// opacity correction), shading, camera and image size; its time is RenderWindow::Render().
// The last line is JSON.
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <string>
#include <vector>

#include "bench_util.h"
#include "vos/compose/tf_json.h"
#include "vos/compose/transfer_function.h"
#include "vos/core/error.h"
#include "vos/core/parallel.h"
#include "vos/io/read_volume.h"
#include "vos/quality/dvr.h"

#ifdef VOS_HAVE_VTK
#include <vtkCamera.h>
#include <vtkColorTransferFunction.h>
#include <vtkFixedPointVolumeRayCastMapper.h>
#include <vtkFloatArray.h>
#include <vtkImageData.h>
#include <vtkNew.h>
#include <vtkPiecewiseFunction.h>
#include <vtkPointData.h>
#include <vtkRenderWindow.h>
#include <vtkRenderer.h>
#include <vtkShortArray.h>
#include <vtkUnsignedCharArray.h>
#include <vtkUnsignedShortArray.h>
#include <vtkVolume.h>
#include <vtkVolumeProperty.h>
#endif

namespace {

struct Entry {
  const char* file;
  glm::dvec3 spacing;
  const char* preset;
};

// PLATFORM.md's peer table (its CPU DVR column: VTK, 512², 2 threads).
const Entry kVolumes[] = {
    {"ctchest_64x64x64_uint8.raw", {1, 1, 1}, "ct-soft-tissue"},
    {"headsq_64x64x93_int16.raw", {3.2, 3.2, 1.5}, "ct-soft-tissue"},
    {"tooth_103x94x161_uint8.raw", {1, 1, 1}, "ct-soft-tissue"},
    {"lidc2chest_128x128x133_uint8.raw", {2.8125, 2.8125, 2.5}, "ct-soft-tissue"},
    {"lidc2chest_256x256x133_uint8.raw.gz", {1.40625, 1.40625, 2.5}, "ct-soft-tissue"},
    {"stent_128x128x256_uint8.raw.gz", {1, 1, 1}, "ct-soft-tissue"},
    {"stent_128x128x256_int16.raw.gz", {1, 1, 1}, "ct-soft-tissue"},
    {"kiwi_128x128x128_uint8.raw", {0.46875, 0.46875, 0.5}, "mri"},
    {"colin27_ch2_181x217x181_uint8.nii.gz", {1, 1, 1}, "mri"},
};

[[noreturn]] void usage() {
  std::fprintf(stderr,
               "usage: bench_dvr [--file NAME|PATH] [--tf PRESET|FILE] [--size 512] [--runs 5] [--step 0.5] "
               "[--shading] [--no-skip] [--cell 4] [--threads N] [--no-vtk]\n");
  std::exit(2);
}

#ifdef VOS_HAVE_VTK
vtkSmartPointer<vtkImageData> to_vtk(const vos::Volume& v) {
  auto img = vtkSmartPointer<vtkImageData>::New();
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
  img->GetPointData()->SetScalars(arr);
  return img;
}

// VTK's render time per frame over the same views (median of runs), or < 0 if unavailable.
vos::bench::Timing vtk_dvr(const vos::Volume& v, const vos::TransferFunction& tf, const std::vector<vos::Camera>& cams,
                           const vos::DvrOptions& opt, int runs) {
  auto img = to_vtk(v);
  vtkNew<vtkFixedPointVolumeRayCastMapper> mapper;
  mapper->SetInputData(img);
  const double min_sp = std::min({v.spacing().x, v.spacing().y, v.spacing().z});
  mapper->AutoAdjustSampleDistancesOff();
  mapper->SetSampleDistance(float(opt.step * min_sp));
  mapper->SetImageSampleDistance(1.0f);
  mapper->SetNumberOfThreads(vos::active_threads());
  vtkNew<vtkColorTransferFunction> color;
  for (const auto& p : tf.color) color->AddRGBPoint(p.x, p.rgb.x, p.rgb.y, p.rgb.z);
  vtkNew<vtkPiecewiseFunction> opacity;
  for (const auto& p : tf.opacity) opacity->AddPoint(p.x, p.alpha, p.midpoint, p.sharpness);
  vtkNew<vtkVolumeProperty> prop;
  prop->SetColor(color);
  prop->SetScalarOpacity(opacity);
  prop->SetScalarOpacityUnitDistance(min_sp);
  prop->SetInterpolationTypeToLinear();
  if (opt.shading) {
    prop->ShadeOn();
    prop->SetAmbient(opt.ambient);
    prop->SetDiffuse(opt.diffuse);
    prop->SetSpecular(opt.specular);
    prop->SetSpecularPower(opt.shininess);
  }
  vtkNew<vtkVolume> volume;
  volume->SetMapper(mapper);
  volume->SetProperty(prop);
  vtkNew<vtkRenderer> ren;
  ren->AddVolume(volume);
  ren->SetBackground(0, 0, 0);
  vtkNew<vtkRenderWindow> win;
  win->SetSize(cams[0].width, cams[0].height);
  win->AddRenderer(ren);
  win->SetOffScreenRendering(1);
  auto place = [&](const vos::Camera& c) {
    vtkCamera* vc = ren->GetActiveCamera();
    const glm::vec3 eye = vos::eye_position(c);
    vc->SetPosition(eye.x, eye.y, eye.z);
    vc->SetFocalPoint(c.target.x, c.target.y, c.target.z);
    vc->SetViewUp(c.up.x, c.up.y, c.up.z);
    vc->SetViewAngle(c.fov_y_deg);
    vc->SetClippingRange(0.01 * glm::length(eye - c.target), 3.0 * glm::length(eye - c.target));
  };
  return vos::bench::time_runs(
      [&] {
        for (const auto& c : cams) {
          place(c);
          win->Render();
        }
      },
      runs);
}
#endif

}  // namespace

int main(int argc, char** argv) {
  std::string file, tf_spec;
  int size = 512, runs = 5, threads = 0;
  vos::DvrOptions opt;
  bool use_vtk = true;
  for (int i = 1; i < argc; ++i) {
    const std::string a = argv[i];
    auto next = [&]() -> std::string {
      if (i + 1 >= argc) usage();
      return argv[++i];
    };
    if (a == "--file") file = next();
    else if (a == "--tf") tf_spec = next();
    else if (a == "--size") size = std::atoi(next().c_str());
    else if (a == "--runs") runs = std::atoi(next().c_str());
    else if (a == "--step") opt.step = std::strtof(next().c_str(), nullptr);
    else if (a == "--threads") threads = std::atoi(next().c_str());
    else if (a == "--shading") opt.shading = true;
    else if (a == "--no-skip") opt.empty_space_skipping = false;
    else if (a == "--cell") opt.macro_cell = std::atoi(next().c_str());
    else if (a == "--no-vtk") use_vtk = false;
    else usage();
  }
  if (size < 16 || size > 8192 || runs < 1) usage();
  vos::ThreadLimit limit(threads);
  const auto data = vos::bench::shared_data_dir();

  std::vector<Entry> todo;
  if (!file.empty()) {
    Entry e{file.c_str(), {1, 1, 1}, "ct-soft-tissue"};
    for (const Entry& k : kVolumes)
      if (file == k.file || std::filesystem::path(file).filename() == k.file) e = {file.c_str(), k.spacing, k.preset};
    todo.push_back(e);
  } else {
    for (const Entry& k : kVolumes)
      if (std::filesystem::exists(data / k.file)) todo.push_back(k);
  }
  if (todo.empty()) {
    std::printf("bench_dvr: no volumes found in %s; nothing to measure\n", data.string().c_str());
    std::printf("{\"bench\":\"dvr\",\"skipped\":true}\n");
    return 0;
  }
#ifdef VOS_HAVE_VTK
  const bool vtk_ok = use_vtk && std::getenv("DISPLAY");
  if (use_vtk && !vtk_ok) std::printf("VTK comparison skipped: no $DISPLAY (run under xvfb-run)\n");
#else
  (void)use_vtk;
  std::printf("VTK comparison not built (configure with -DVOS_WITH_VTK=ON)\n");
#endif
  std::printf(
      "DVR %dx%d, step %.2g voxel, shading %s, empty-space skipping %s, %d threads, 4 views/run, median of %d\n", size,
      size, double(opt.step), opt.shading ? "on" : "off", opt.empty_space_skipping ? "on" : "off",
      vos::active_threads(), runs);
  std::printf("%-38s %-14s %-15s %9s %9s %11s %8s %9s %7s\n", "volume", "dims", "tf", "cold ms", "ms/frame",
              "samples/fr", "empty %", "VTK ms", "ratio");
  std::string json = "{\"bench\":\"dvr\",\"size\":" + std::to_string(size) +
                     ",\"threads\":" + std::to_string(vos::active_threads()) +
                     ",\"shading\":" + (opt.shading ? "true" : "false") + ",\"volumes\":[";
  bool first = true;
  for (const Entry& e : todo) {
    try {
      const std::string path = std::filesystem::exists(e.file) ? std::string(e.file) : (data / e.file).string();
      // Raw files carry no spacing: take MANIFEST.md's; NIfTI files have their own.
      const bool raw_file = path.find(".raw") != std::string::npos;
      vos::RawOptions raw;
      if (raw_file) raw.spacing = e.spacing;
      vos::Volume v = vos::read_volume(path, raw);
      const vos::ValueRange r = v.range();
      vos::TfLoadOptions lo;
      lo.range = vos::preset_range_for(r.min, r.max);
      const std::string tf_name = tf_spec.empty() ? e.preset : tf_spec;
      const vos::TransferFunction tf = vos::load_transfer_function(tf_name, lo);
      std::vector<vos::Camera> cams;
      for (float az : {30.0f, 120.0f, 210.0f, 300.0f})
        cams.push_back(vos::volume_camera(v, az, 20.0f, 1.0f, size, size));

      double cold = 0;
      vos::DvrStats st;
      std::uint64_t samples = 0;
      {
        const double t0 = vos::bench::now_ms();
        vos::DvrRenderer dvr(v, opt);
        dvr.set_transfer_function(tf);
        vos::Image img = dvr.render(cams[0], &st);
        cold = vos::bench::now_ms() - t0;
        const vos::bench::Timing t = vos::bench::time_runs(
            [&] {
              samples = 0;
              for (const auto& c : cams) {
                dvr.render_into(c, img, &st);
                samples += st.samples;
              }
            },
            runs);
        const double per_frame = t.median_ms / double(cams.size());
        double vtk_ms = -1;
#ifdef VOS_HAVE_VTK
        if (vtk_ok) vtk_ms = vtk_dvr(v, tf, cams, opt, runs).median_ms / double(cams.size());
#endif
        const glm::ivec3 d = v.dims();
        char dims[64];
        std::snprintf(dims, sizeof dims, "%dx%dx%d", d.x, d.y, d.z);
        char vtk_txt[32] = "-", ratio_txt[32] = "-";
        if (vtk_ms > 0) {
          std::snprintf(vtk_txt, sizeof vtk_txt, "%.1f", vtk_ms);
          std::snprintf(ratio_txt, sizeof ratio_txt, "%.2f", per_frame / vtk_ms);
        }
        std::printf("%-38s %-14s %-15s %9.1f %9.1f %11.3g %8.1f %9s %7s\n",
                    std::filesystem::path(e.file).filename().c_str(), dims, tf_name.c_str(), cold, per_frame,
                    double(samples) / double(cams.size()), 100.0 * dvr.empty_fraction(), vtk_txt, ratio_txt);
        char buf[512];
        std::snprintf(
            buf, sizeof buf,
            "%s{\"volume\":\"%s\",\"tf\":\"%s\",\"cold_ms\":%.2f,\"ms_per_frame\":%.2f,\"samples_per_frame\":%.0f,"
            "\"empty_cell_fraction\":%.3f,\"vtk_ms_per_frame\":%.2f}",
            first ? "" : ",", std::filesystem::path(e.file).filename().c_str(), tf_name.c_str(), cold, per_frame,
            double(samples) / double(cams.size()), dvr.empty_fraction(), vtk_ms);
        json += buf;
        first = false;
      }
    } catch (const vos::Error& err) {
      std::printf("%-38s skipped: %s\n", e.file, err.what());
    }
  }
  json += "]}";
  std::printf("%s\n", json.c_str());
  return 0;
}
