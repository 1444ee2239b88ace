// Placement of transfer functions on the data (tf_placement.h).
#include "vos/compose/tf_placement.h"

#include <algorithm>
#include <charconv>
#include <cmath>

#include "vos/core/error.h"

namespace vos {

namespace {

std::string fmt(double v) {
  char buf[40];
  const auto r = std::to_chars(buf, buf + sizeof buf, v, std::chars_format::general, 6);
  return std::string(buf, r.ptr);
}
std::string interval(double lo, double hi) {
  std::string s = "[";  // built by appending: GCC 12 warns falsely (-Wrestrict) on "literal" + temporary
  s += fmt(lo);
  s += ", ";
  s += fmt(hi);
  s += "]";
  return s;
}

bool valid_range(IntensityRange r) { return r.hi > r.lo && std::isfinite(r.hi - r.lo); }

// Maps one list of points linearly (or in log10) from [from] onto [to].
template <class P> void map_points(std::vector<P>& pts, IntensityRange from, IntensityRange to, bool log) {
  if (log) {
    const double a = std::log10(from.lo), b = std::log10(from.hi), c = std::log10(to.lo), d = std::log10(to.hi);
    for (auto& p : pts) {
      const double u = (std::log10(p.x) - a) / (b - a);
      p.x = std::pow(10.0, c + u * (d - c));
    }
    return;
  }
  const double k = (to.hi - to.lo) / (from.hi - from.lo);
  for (auto& p : pts) p.x = to.lo + (p.x - from.lo) * k;
}

// ParaView's rescale of one point list: its own [first, last] onto `to`. A single point is
// stretched to both ends, as ParaView's normalisation does. Log space only when the preset is
// log and every bound is positive.
template <class P>
void rescale_own_range(std::vector<P>& pts, IntensityRange to, bool log, std::string_view what, const char* field) {
  if (pts.empty()) return;
  if (pts.size() == 1) {
    P second = pts[0];
    pts[0].x = to.lo;
    second.x = to.hi;
    pts.push_back(second);
    return;
  }
  const IntensityRange from{pts.front().x, pts.back().x};
  if (!(from.hi > from.lo)) {  // all points at one x: a step at that x stays a step in the middle
    const double mid = 0.5 * (to.lo + to.hi);
    for (auto& p : pts) p.x = mid;
    return;
  }
  if (!std::isfinite(from.hi - from.lo))
    throw Error(what, std::string(field) + " span " + interval(from.lo, from.hi) + ", too wide to rescale");
  map_points(pts, from, to, log && from.lo > 0.0 && to.lo > 0.0);
}

// Clean up the last bits of a linear map (0.06·255 = 15.299999999999999 → 15.3): round to the
// decimal digit ~1e-9 of the range, far below an intensity step.
void tidy(TransferFunction& tf, IntensityRange r) {
  const int digits = std::clamp(9 - int(std::ceil(std::log10(r.hi - r.lo))), -22, 22);
  const double p10 = std::pow(10.0, std::abs(digits));
  auto t = [digits, p10](double x) { return digits >= 0 ? std::round(x * p10) / p10 : std::round(x / p10) * p10; };
  for (auto& p : tf.color) p.x = t(p.x);
  for (auto& p : tf.opacity) p.x = t(p.x);
}

}  // namespace

std::string_view to_string(TfUnits u) {
  switch (u) {
    case TfUnits::Relative: return "relative (ParaView preset)";
    case TfUnits::Normalized: return "normalised (vos preset)";
    case TfUnits::Hounsfield: return "Hounsfield units";
    case TfUnits::Absolute: return "data values";
  }
  return "?";
}

IntensityRange preset_range_for(const IntensityInfo& d) {
  if (!std::isfinite(d.min) || !std::isfinite(d.max) || d.max < d.min)
    throw Error("intensity range", interval(d.min, d.max) + " is not a valid range");
  if (d.hounsfield) return {-1024.0, 3071.0};
  if (d.min >= 0.0 && d.max <= 255.0) return {0.0, 255.0};
  if (d.max == d.min) return {d.min, d.min + 1.0};
  return {d.min, d.max};
}

IntensityRange preset_range_for(double source_min, double source_max) {
  IntensityInfo d;
  d.min = source_min;
  d.max = source_max;
  return preset_range_for(d);
}

void rescale_intensities(TransferFunction& tf, IntensityRange from, IntensityRange to, std::string_view what) {
  if (!valid_range(from))
    throw Error(what, "cannot rescale from " + interval(from.lo, from.hi) + ": the range is empty or too wide");
  if (!valid_range(to))
    throw Error(what, "cannot rescale onto " + interval(to.lo, to.hi) + ": the range is empty or too wide");
  map_points(tf.color, from, to, false);
  map_points(tf.opacity, from, to, false);
  const double k = (to.hi - to.lo) / (from.hi - from.lo);
  for (auto& a : tf.annotations) a.value = to.lo + (a.value - from.lo) * k;
}

PlacedTf place_transfer_function(TransferFunction tf, TfUnits units, const IntensityInfo& data,
                                 const PlacementOptions& o, std::string_view what) {
  PlacedTf out;
  if (!std::isfinite(data.min) || !std::isfinite(data.max) || data.max < data.min)
    throw Error(what, "the data range " + interval(data.min, data.max) + " is not valid");
  if (o.has_range && !valid_range(o.range))
    throw ParamError("range", interval(o.range.lo, o.range.hi) + " must have LO < HI (for " + std::string(what) + ")");
  const std::string src(what);
  auto span_of = [&](const TransferFunction& t) {
    const auto [lo, hi] = t.varying_range();
    return IntensityRange{lo, hi};
  };
  switch (units) {
    case TfUnits::Relative:
    case TfUnits::Absolute: {
      if (tf.indexed) {  // categories are values, never rescaled (ParaView neither)
        out.how = "categorical map, values as written";
        break;
      }
      const bool rescale = units == TfUnits::Relative ? (o.rescale || o.has_range) : o.has_range;
      if (!rescale) {
        out.how = std::string(units == TfUnits::Relative ? "ParaView preset" : "data values") + ", values as written";
        break;
      }
      IntensityRange to = o.has_range ? o.range : IntensityRange{data.min, data.max};
      if (!(to.hi > to.lo)) to.hi = to.lo + 1.0;  // a constant volume
      bool log = tf.log_scale;
      if (log && !(to.lo > 0.0)) {
        // ParaView's adjustment for log ranges (vtkSMCoreUtilities::AdjustRangeForLog).
        const IntensityRange before = to;
        to = to.hi > 0.0 ? IntensityRange{to.hi * 1e-4, to.hi} : IntensityRange{1e-4, 1.0};
        out.warnings.push_back(src + ": UseLogScale needs a positive range; rescaled onto " + interval(to.lo, to.hi) +
                               " instead of " + interval(before.lo, before.hi));
      }
      rescale_own_range(tf.color, to, log, what, "RGBPoints");
      rescale_own_range(tf.opacity, to, log, what, "Points");
      out.how = std::string(o.has_range ? "rescaled onto --range " : "rescaled to the data range ") +
                interval(to.lo, to.hi) + (log ? " (log scale)" : "");
      break;
    }
    case TfUnits::Normalized: {
      const IntensityRange to = o.has_range ? o.range : preset_range_for(data);
      rescale_intensities(tf, {0.0, 1.0}, to, what);
      tidy(tf, to);
      out.how = "vos preset on " + interval(to.lo, to.hi) +
                (o.has_range                            ? " (--range)"
                 : data.hounsfield                      ? " (the 12-bit CT range, Hounsfield data)"
                 : data.min >= 0.0 && data.max <= 255.0 ? " (8-bit data)"
                                                        : " (the data range)");
      break;
    }
    case TfUnits::Hounsfield: {
      const IntensityRange hu{kHuAnchorLow, kHuAnchorHigh};
      if (o.has_range) {
        rescale_intensities(tf, hu, o.range, what);
        out.how = "Hounsfield preset, HU " + interval(hu.lo, hu.hi) + " placed on --range " +
                  interval(o.range.lo, o.range.hi);
      } else if (data.hounsfield || !o.rescale) {
        out.how = data.hounsfield ? "Hounsfield preset on Hounsfield data, values as they are"
                                  : "Hounsfield preset, values as they are (--no-rescale: the data are taken as HU)";
      } else if (data.has_percentiles()) {
        rescale_intensities(tf, hu, {data.p_low, data.p_high}, what);
        out.how = "Hounsfield preset on non-HU data: HU " + fmt(hu.lo) + " at the " + fmt(kPercentileLow) +
                  " % percentile (" + fmt(data.p_low) + "), HU +" + fmt(hu.hi) + " at the " + fmt(kPercentileHigh) +
                  " % percentile (" + fmt(data.p_high) + ")";
      } else {
        const IntensityRange to{data.min, data.max > data.min ? data.max : data.min + 1.0};
        rescale_intensities(tf, hu, to, what);
        out.how = "Hounsfield preset on non-HU data, HU " + interval(hu.lo, hu.hi) + " placed on min..max " +
                  interval(to.lo, to.hi);
        out.warnings.push_back(src +
                               ": the data have no robust percentiles (a model from an older vos?); the "
                               "Hounsfield preset is placed on min..max, which follows outliers; re-run "
                               "`vos precompute`, or give --range or --no-rescale");
      }
      break;
    }
  }
  tf.validate(what);
  const IntensityRange s = span_of(tf);
  if (!tf.indexed && (s.hi < data.min || s.lo > data.max))
    out.warnings.push_back(src + ": the transfer function spans " + interval(s.lo, s.hi) + " but the data lie in " +
                           interval(data.min, data.max) +
                           ": every sample shows its end colour (give --range, or "
                           "drop --no-rescale)");
  out.tf = std::move(tf);
  return out;
}

std::vector<std::string> describe_placement(const IntensityInfo& d) {
  std::vector<std::string> lines;
  lines.push_back("ParaView presets: rescaled to the data range " + interval(d.min, d.max) +
                  " (--no-rescale keeps their values)");
  const IntensityRange r = preset_range_for(d);
  lines.push_back("vos presets (ct-soft-tissue, ct-bone, mri, fruit): on " + interval(r.lo, r.hi) +
                  (d.hounsfield                     ? " (12-bit CT range, Hounsfield data)"
                   : d.min >= 0.0 && d.max <= 255.0 ? " (8-bit data)"
                                                    : " (data range)"));
  if (d.hounsfield)
    lines.push_back("Hounsfield presets (CT-Bone, CT-Soft-Tissue, ...): used as they are (the data are HU)");
  else if (d.has_percentiles())
    lines.push_back("Hounsfield presets (CT-Bone, CT-Soft-Tissue, ...): the data are not marked HU; HU -1000 -> " +
                    fmt(d.p_low) + " (" + fmt(kPercentileLow) + " % percentile), HU +1000 -> " + fmt(d.p_high) + " (" +
                    fmt(kPercentileHigh) + " % percentile); --no-rescale uses them as HU");
  else
    lines.push_back(
        "Hounsfield presets (CT-Bone, CT-Soft-Tissue, ...): the data are not marked HU and have no "
        "percentiles; HU [-1000, 1000] -> min..max");
  return lines;
}

}  // namespace vos
