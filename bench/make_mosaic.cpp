// A deterministic synthetic mosaic for the long-route benchmark (docs/performance.md, "Long
// routes"): 2 x 2 tiles of 1 x 1 degree (3601 x 3601 cells at 1 arc-second, or 10801 x 10801 at
// 1/3) of fractal relief with ridges and valleys, written as GeoTIFFs with GDAL's C++ API at run
// time, a VRT over them (the equivalent of the list, for comparison), and geo scenarios of S-T
// routes of the given lengths across the tile seams, over the list of the four tiles. The relief is
// a sum of hashed value-noise octaves, half of them folded into ridges (1 - |n|): the same files on
// every machine, nothing committed. With --flight linear|early the routes carry a fixed wing's
// vehicle.flight (the path as flown, docs/real-terrain.md) with that altitude rule, written as
// route_<km>km_flight_<rule>.json beside the tiles, so the routes without it stay as they were.
//   uavplan_make_mosaic DIR [--third] [--routes 25,50,100,150] [--flight linear|early]
#include <gdal_priv.h>
#include <gdal_utils.h>

#include <cmath>
#include <cstdint>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <sstream>
#include <string>
#include <vector>

namespace {

// A hash of the lattice point to [-1, 1].
double lattice_value(std::int64_t i, std::int64_t j, std::uint32_t octave) {
  std::uint64_t h = static_cast<std::uint64_t>(i) * 0x9E3779B97F4A7C15ull ^
                    static_cast<std::uint64_t>(j) * 0xC2B2AE3D27D4EB4Full ^
                    (static_cast<std::uint64_t>(octave) + 1) * 0x165667B19E3779F9ull;
  h ^= h >> 31;
  h *= 0xBF58476D1CE4E5B9ull;
  h ^= h >> 27;
  return static_cast<double>(h >> 11) / static_cast<double>(1ull << 53) * 2.0 - 1.0;
}

// Smoothly interpolated value noise at (x, y) in lattice units.
double value_noise(double x, double y, std::uint32_t octave) {
  const double fx = std::floor(x), fy = std::floor(y);
  const auto i = static_cast<std::int64_t>(fx), j = static_cast<std::int64_t>(fy);
  const double tx = x - fx, ty = y - fy;
  const double sx = tx * tx * (3 - 2 * tx), sy = ty * ty * (3 - 2 * ty);
  const double a = lattice_value(i, j, octave), b = lattice_value(i + 1, j, octave);
  const double c = lattice_value(i, j + 1, octave), d = lattice_value(i + 1, j + 1, octave);
  return (a + (b - a) * sx) + ((c + (d - c) * sx) - (a + (b - a) * sx)) * sy;
}

// Height in metres at (lon, lat): octaves from 40 km down to 60 m, ridged in the lower half.
double relief_m(double lon, double lat) {
  const double x_km = lon * 111.32 * std::cos(45.5 * M_PI / 180.0), y_km = lat * 111.32;
  double z = 0.0, wavelength_km = 40.0, amplitude = 900.0;
  for (std::uint32_t o = 0; o < 10; ++o) {
    const double n = value_noise(x_km / wavelength_km, y_km / wavelength_km, o);
    z += amplitude * (o < 5 ? 1.0 - 2.0 * std::abs(n) : n);
    wavelength_km *= 0.5;
    amplitude *= 0.5;
  }
  return std::max(5.0, 1200.0 + z);
}

std::string write_tile(const std::string& dir, int lon0, int lat0, int cells) {
  char name[64];
  std::snprintf(name, sizeof name, "N%02dE%03d.tif", lat0, lon0);
  const std::string path = (std::filesystem::path(dir) / name).string();
  GDALDriver* gtiff = GetGDALDriverManager()->GetDriverByName("GTiff");
  char** options = nullptr;
  options = CSLSetNameValue(options, "TILED", "YES");
  options = CSLSetNameValue(options, "COMPRESS", "DEFLATE");
  GDALDataset* ds = gtiff->Create(path.c_str(), cells, cells, 1, GDT_Float32, options);
  CSLDestroy(options);
  // SRTM layout: cell centres on whole arc-second multiples, the tile's edges half a cell out.
  const double step = 1.0 / (cells - 1);
  double gt[6] = {lon0 - step / 2, step, 0, lat0 + 1 + step / 2, 0, -step};
  ds->SetGeoTransform(gt);
  OGRSpatialReference wgs84;
  wgs84.importFromEPSG(4326);
  ds->SetSpatialRef(&wgs84);
  std::vector<float> row(static_cast<std::size_t>(cells));
  for (int r = 0; r < cells; ++r) {
    const double lat = lat0 + 1 - r * step;
    for (int c = 0; c < cells; ++c) row[c] = static_cast<float>(relief_m(lon0 + c * step, lat));
    if (ds->GetRasterBand(1)->RasterIO(GF_Write, 0, r, cells, 1, row.data(), cells, 1, GDT_Float32,
                                       0, 0, nullptr) != CE_None) {
      throw std::runtime_error("cannot write " + path);
    }
  }
  GDALClose(ds);
  return path;
}

// S and T on the line through the mosaic's centre (7.0 E, 46.0 N), crossing both seams.
// The terrain is the list of the four tiles (terrain.path as an array: GDAL mosaics them in
// memory). Lattice: lambda_z = LAMBDA_Z levels of 50 m per 1 km plane caps the climb at
// atan(LAMBDA_Z * 50 / 1000); at 2 (5.7 deg) the 50 and 150 km routes met slopes no path could
// climb, so it is 4 (11.3 deg), still within the 20 deg climb and 15 deg dive limits.
constexpr int kLambdaZ = 4;

// A survey fixed wing cruising at 20 m/s airspeed (such aircraft cruise at about 15-25 m/s) banking
// at most 30 deg in a mission turn: well inside the autopilots' roll limits (PX4 FW_R_LIM 50 deg,
// ArduPilot ROLL_LIMIT_DEG 45 deg by default), leaving the rest for gusts and wind. R = v^2 / (g
// tan(bank)) = 70.65 m, so a 45 deg turn (the routes' max_turn_deg) cuts d = R tan(22.5 deg) = 29.3
// m of each leg, well within the 1 km planes' legs.
nlohmann::json fixed_wing(const std::string& altitude) {
  return {{"type", "fixed_wing"},
          {"cruise_speed_mps", 20},
          {"takeoff", false},
          {"flight", {{"bank_deg", 30}, {"altitude", altitude}}}};
}

// flight_altitude: empty for no vehicle section (the polyline is judged), else the flight model's
// altitude rule.
nlohmann::json route(const std::vector<std::string>& tiles, double length_km,
                     const std::string& flight_altitude) {
  const double half_deg_lat = length_km / 2 / 111.32 / std::sqrt(2.0);
  const double half_deg_lon = half_deg_lat / std::cos(46.0 * M_PI / 180.0);
  nlohmann::json j = {
      {"name", "synthetic-" + std::to_string(static_cast<int>(length_km)) + "km"},
      {"terrain", {{"kind", "geo_raster"}, {"path", tiles}, {"nodata", "error"}}},
      {"frame", {{"stage_axis", "s_to_t"}, {"corridor_half_width_m", 600}, {"margin_m", 200}}},
      {"threats",
       {{"gaussian_peaks", nlohmann::json::array()},
        {"no_fly_cylinders", nlohmann::json::array()}}},
      {"start",
       {{"lon_deg", 7.0 - half_deg_lon},
        {"lat_deg", 46.0 - half_deg_lat},
        {"alt_m", 80},
        {"alt_ref", "agl"}}},
      {"target",
       {{"lon_deg", 7.0 + half_deg_lon},
        {"lat_deg", 46.0 + half_deg_lat},
        {"alt_m", 80},
        {"alt_ref", "agl"}}},
      {"lattice",
       {{"n", "auto"},
        {"h_x_m", 1000},
        {"h_y_m", 200},
        {"h_z_m", 50},
        {"lambda_y", 2},
        {"lambda_z", kLambdaZ}}},
      {"constraints",
       {{"min_segment_m", 500},
        {"max_turn_deg", 45},
        {"max_climb_deg", 20},
        {"max_dive_deg", 15},
        {"clearance_m", 80},
        {"z_max_m", 4500},
        {"sampling_step_m", 30}}},
      {"cost", {{"w1", 0.2}, {"w2", 0.8}}}};
  if (!flight_altitude.empty()) {
    j["name"] = j["name"].get<std::string>() + "-flight-" + flight_altitude;
    j["vehicle"] = fixed_wing(flight_altitude);
  }
  return j;
}

}  // namespace

int main(int argc, char** argv) {
  if (argc < 2) {
    std::fprintf(stderr,
                 "usage: %s DIR [--third] [--routes 25,50,100,150] [--flight linear|early]\n",
                 argv[0]);
    return 2;
  }
  const std::string dir = argv[1];
  bool third = false;
  std::string flight;  // the altitude rule of the routes' vehicle.flight; empty: none
  std::vector<double> routes = {25, 50, 100, 150};
  for (int i = 2; i < argc; ++i) {
    const std::string a = argv[i];
    if (a == "--third") {
      third = true;
    } else if (a == "--routes" && i + 1 < argc) {
      routes.clear();
      std::stringstream list(argv[++i]);
      for (std::string v; std::getline(list, v, ',');) routes.push_back(std::stod(v));
    } else if (a == "--flight" && i + 1 < argc) {
      flight = argv[++i];
      if (flight != "linear" && flight != "early") {
        std::fprintf(stderr, "--flight: %s: expected linear or early\n", flight.c_str());
        return 2;
      }
    } else {
      std::fprintf(stderr, "unknown argument %s\n", a.c_str());
      return 2;
    }
  }
  std::filesystem::create_directories(dir);
  GDALAllRegister();
  const int cells = third ? 10801 : 3601;
  std::vector<std::string> tiles;
  for (int lat0 : {45, 46}) {
    for (int lon0 : {6, 7}) tiles.push_back(write_tile(dir, lon0, lat0, cells));
  }
  std::vector<const char*> names;
  for (const std::string& t : tiles) names.push_back(t.c_str());
  const std::string vrt = (std::filesystem::path(dir) / "mosaic.vrt").string();
  int failed = 0;
  GDALDatasetH v = GDALBuildVRT(vrt.c_str(), static_cast<int>(names.size()), nullptr, names.data(),
                                nullptr, &failed);
  if (v == nullptr || failed) return 1;
  GDALClose(v);
  for (const double km : routes) {
    const std::string stem = "route_" + std::to_string(static_cast<int>(km)) + "km" +
                             (flight.empty() ? "" : "_flight_" + flight);
    const std::string path = (std::filesystem::path(dir) / (stem + ".json")).string();
    std::vector<std::string> names;
    for (const std::string& t : tiles) names.push_back(std::filesystem::path(t).filename());
    std::ofstream(path) << route(names, km, flight).dump(2) << '\n';
    std::printf("%s\n", path.c_str());
  }
  return 0;
}
