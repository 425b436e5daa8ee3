// Crater catalogs (docs/terrain.md): a CSV file streamed one row at a time, filtered by
// diameter and by distance from the frame centre, each kept crater a circle on the map.
#include <algorithm>
#include <cctype>
#include <cerrno>
#include <charconv>
#include <chrono>
#include <cmath>
#include <cstring>
#include <deque>
#include <fstream>
#include <string>
#include <string_view>
#include <vector>

#include "lunarsite/terrain.hpp"
#include "lunarsite/units.hpp"

namespace lunarsite::terrain {
namespace {

// The farthest a crater's rim may reach from the frame's centre, as an angle: 0.999 pi, 5.5 km short
// of the antipode, where the map stretches lengths across the radius by c / sin c = 1000.
constexpr double kMaxRimAngle = 0.999 * units::kPi;

// One CSV record's fields (RFC 4180 quoting: "a, b" and "" inside quotes), as views into
// `line` or into `scratch` for the quoted ones (a deque: growing it keeps the earlier fields'
// strings where they are). Returns false for an unterminated quote.
bool split_csv(std::string_view line, std::vector<std::string_view>& fields, std::deque<std::string>& scratch,
               std::vector<std::size_t>& starts) {
  fields.clear(), starts.clear();
  std::size_t i = 0, quoted = 0;
  while (true) {
    starts.push_back(i);
    if (i < line.size() && line[i] == '"') {
      if (scratch.size() <= quoted) scratch.emplace_back();
      std::string& s = scratch[quoted++];
      s.clear();
      ++i;
      bool closed = false;
      while (i < line.size()) {
        if (line[i] == '"') {
          if (i + 1 < line.size() && line[i + 1] == '"') s += '"', i += 2;
          else { ++i, closed = true; break; }
        } else {
          s += line[i++];
        }
      }
      if (!closed) return false;
      fields.emplace_back(s);
      while (i < line.size() && line[i] != ',') ++i;  // text after the closing quote is ignored
    } else {
      const std::size_t end = std::min(line.find(',', i), line.size());
      fields.push_back(line.substr(i, end - i));
      i = end;
    }
    if (i >= line.size()) return true;
    ++i;  // the comma
  }
}

std::string_view trim(std::string_view s) {
  while (!s.empty() && std::isspace(static_cast<unsigned char>(s.front()))) s.remove_prefix(1);
  while (!s.empty() && std::isspace(static_cast<unsigned char>(s.back()))) s.remove_suffix(1);
  return s;
}

std::string lower(std::string_view s) {
  std::string o(s);
  for (char& c : o) c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
  return o;
}

struct Columns {
  int lat = -1, lon = -1, diam = -1, id = -1;
  std::string lat_name, lon_name, diam_name;
};

Columns find_columns(const std::vector<std::string_view>& header, CraterCatalogSource::Format format) {
  Columns c;
  for (std::size_t k = 0; k < header.size(); ++k) {
    const std::string h = lower(trim(header[k]));
    const int i = static_cast<int>(k);
    if (format == CraterCatalogSource::Format::kRobbins) {
      if (h == "lat_circ_img") c.lat = i, c.lat_name = std::string(trim(header[k]));
      else if (h == "lon_circ_img") c.lon = i, c.lon_name = std::string(trim(header[k]));
      else if (h == "diam_circ_img") c.diam = i, c.diam_name = std::string(trim(header[k]));
      else if (h == "crater_id") c.id = i;
    } else {
      auto starts = [&h](const char* p) { return h.rfind(p, 0) == 0; };
      if (c.lat < 0 && starts("lat")) c.lat = i, c.lat_name = std::string(trim(header[k]));
      else if (c.lon < 0 && starts("lon")) c.lon = i, c.lon_name = std::string(trim(header[k]));
      else if (c.diam < 0 && starts("diam")) c.diam = i, c.diam_name = std::string(trim(header[k]));
      else if (c.id < 0 && (h == "name" || h == "crater_id" || h == "id")) c.id = i;
    }
  }
  return c;
}

}  // namespace

std::vector<Circle> read_crater_catalog(const CraterCatalogSource& src, const MapProjection& projection,
                                        CatalogReport& report, std::vector<std::string>* ids) {
  const auto t0 = std::chrono::steady_clock::now();
  report = CatalogReport{};
  report.file = src.file;
  const bool robbins = src.format == CraterCatalogSource::Format::kRobbins;
  errno = 0;
  std::ifstream in(src.file, std::ios::binary);
  if (!in) {
    const int err = errno;
    throw ScenarioError(src.at.file, src.at.line, src.at.column, src.at.key + ".file",
                        "'" + src.at.key + ".file': cannot open the catalog '" + src.file +
                            "': " + (err ? std::strerror(err) : "unknown error"));
  }
  std::vector<char> buffer(1 << 20);
  in.rdbuf()->pubsetbuf(buffer.data(), static_cast<std::streamsize>(buffer.size()));

  const std::string& file = src.file;
  auto fail = [&file](long line, std::size_t column, const std::string& key, const std::string& msg) -> void {
    throw ScenarioError(file, static_cast<int>(line), static_cast<int>(column + 1), key,
                        (key.empty() ? "" : "'" + key + "': ") + msg);
  };

  std::string line;
  std::vector<std::string_view> fields;
  std::deque<std::string> scratch;
  std::vector<std::size_t> starts;
  long line_no = 0;
  Columns cols;
  bool have_header = false;
  const MapFrame frame = projection.frame();
  const double lat0 = frame.lat_deg * units::kDeg, lon0 = frame.lon_deg * units::kDeg;
  const double cos_lat0 = std::cos(lat0);
  const double R = kMoonRadiusKm;
  std::vector<Circle> out;

  auto number = [&](std::size_t k, const std::string& name) -> double {
    const std::string_view f = trim(fields[k]);
    double v = 0.0;
    const char* b = f.data();
    const char* e = f.data() + f.size();
    if (!f.empty() && *b == '+') ++b;
    const auto r = std::from_chars(b, e, v);
    if (r.ec == std::errc::result_out_of_range && r.ptr == e)  // 1e400, 1e-400
      fail(line_no, starts[k], name,
           "must be a number within a double's range (magnitude 2.2e-308 to 1.8e308, or 0), got '" + std::string(f) + "'");
    if (f.empty() || r.ec != std::errc() || r.ptr != e || !std::isfinite(v))
      fail(line_no, starts[k], name, f.empty() ? "is empty" : "must be a number, got '" + std::string(f) + "'");
    return v;
  };

  while (std::getline(in, line)) {
    ++line_no;
    if (!line.empty() && line.back() == '\r') line.pop_back();
    std::string_view view(line);
    if (line_no == 1 && view.size() >= 3 && view.substr(0, 3) == "\xEF\xBB\xBF") view.remove_prefix(3);
    if (trim(view).empty()) continue;
    if (!split_csv(view, fields, scratch, starts)) fail(line_no, view.size(), "", "unterminated quoted field");
    if (!have_header) {
      cols = find_columns(fields, src.format);
      std::string missing;
      if (cols.lat < 0) missing += robbins ? " LAT_CIRC_IMG" : " Latitude";
      if (cols.lon < 0) missing += robbins ? " LON_CIRC_IMG" : " Longitude";
      if (cols.diam < 0) missing += robbins ? " DIAM_CIRC_IMG" : " Diameter";
      if (!missing.empty())
        fail(line_no, 0, "", std::string("the header lacks the column(s)") + missing + " of a " +
                                 (robbins ? "Robbins (2018)" : "crater table") + " catalog");
      const std::string dn = lower(cols.diam_name);
      if (dn.find("(m)") != std::string::npos) fail(line_no, 0, cols.diam_name, "diameters must be in km");
      have_header = true;
      continue;
    }
    const std::size_t need = static_cast<std::size_t>(std::max({cols.lat, cols.lon, cols.diam, cols.id})) + 1;
    if (fields.size() < need)
      fail(line_no, view.size(), "", "has " + std::to_string(fields.size()) + " fields; the header names " +
                                         std::to_string(need) + " or more");
    ++report.rows;
    const auto ilat = static_cast<std::size_t>(cols.lat), ilon = static_cast<std::size_t>(cols.lon),
               idiam = static_cast<std::size_t>(cols.diam);
    const double lat = number(ilat, cols.lat_name);
    double lon = number(ilon, cols.lon_name);
    const double diam = number(idiam, cols.diam_name);
    if (std::abs(lat) > 90) fail(line_no, starts[ilat], cols.lat_name, "must be between -90 and 90 degrees");
    if (lon < -360 || lon > 360) fail(line_no, starts[ilon], cols.lon_name, "must be between -360 and 360 degrees");
    if (!(diam > 0)) fail(line_no, starts[idiam], cols.diam_name, "must be > 0 km");
    if (diam < src.min_diameter_km) {
      ++report.below_min_diameter;
      continue;
    }
    const double r = 0.5 * diam;
    // Along the meridian alone the crater is already too far: no trigonometry for most rows.
    if (std::abs(lat - frame.lat_deg) * units::kDeg * R - r > src.within_km) {
      ++report.beyond_distance;
      continue;
    }
    lon = std::remainder(lon - frame.lon_deg, 360.0) + frame.lon_deg;  // wrapped next to the frame
    const double la = lat * units::kDeg, dlon = lon * units::kDeg - lon0;
    const double h = std::pow(std::sin(0.5 * (la - lat0)), 2) +
                     cos_lat0 * std::cos(la) * std::pow(std::sin(0.5 * dlon), 2);
    const double d = 2.0 * R * std::asin(std::min(1.0, std::sqrt(h)));  // great-circle distance, km
    if (d - r > src.within_km) {
      ++report.beyond_distance;
      continue;
    }
    // The aeqd map stretches lengths across the radial direction by c/sin(c), c the angular
    // distance from the centre: the largest over the rim enlarges the circle so it covers the crater.
    // A rim that reaches around to the frame's antipode (where the stretch is unbounded, and the
    // centre may have no map point) cannot be drawn as a covering circle: refused, not clipped.
    if ((d + r) / R >= kMaxRimAngle)
      fail(line_no, starts[idiam], cols.diam_name,
           "a crater " + std::to_string(static_cast<long long>(std::lround(diam))) + " km across, " +
               std::to_string(static_cast<long long>(std::lround(d))) +
               " km from the frame's centre, reaches around the Moon to its antipode: the map cannot hold its rim");
    const double c = (d + r) / R;
    const double k = c > 1e-8 ? c / std::sin(c) : 1.0;
    Circle circle{projection.to_map(GeoPoint{lat, lon}), r * k};
    out.push_back(circle);
    if (ids) ids->push_back(cols.id >= 0 && static_cast<std::size_t>(cols.id) < fields.size()
                                ? std::string(trim(fields[static_cast<std::size_t>(cols.id)]))
                                : "row " + std::to_string(line_no));
    ++report.kept;
  }
  if (in.bad()) throw ScenarioError(file, 0, 0, "", "cannot read the catalog: " + std::string(std::strerror(errno ? errno : EIO)));
  if (!have_header) throw ScenarioError(file, 0, 0, "", "the catalog is empty: it has no header line");
  report.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  return out;
}

}  // namespace lunarsite::terrain
