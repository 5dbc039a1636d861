// Scenario files, read strictly: every object lists the keys it allows, every key is required
// unless documented otherwise, and every error names the key by its dotted path so that a user
// can find it in the file. Value rules (positive steps, angle ranges) are Scenario::validate()'s
// job; this file only checks shape and types, so the two never disagree about a rule.
#include "uavplan/io/scenario_json.hpp"

#include <cmath>
#include <filesystem>
#include <fstream>
#include <initializer_list>
#include <limits>
#include <set>
#include <sstream>
#include <string_view>
#include <utility>
#include <vector>

#include "io/detail/geo_scenario_json.hpp"
#include "io/detail/json_reader.hpp"
#include "uavplan/core/error.hpp"
#include "uavplan/core/input_file.hpp"

namespace uavplan {
namespace {

using detail::ObjectReader;
using detail::quote_value;
using nlohmann::json;

Extent read_extent(const ObjectReader& r) {
  r.allow_only({"x_min", "x_max", "y_min", "y_max"});
  return {r.number("x_min"), r.number("x_max"), r.number("y_min"), r.number("y_max")};
}

TerrainSpec read_terrain(const ObjectReader& r, const std::string& base_dir) {
  TerrainSpec t;
  const json& kind = r.require("kind");
  if (!kind.is_string() || (kind != "sine" && kind != "raster")) {
    throw InputError(r.child("kind"), quote_value(kind),
                     "expected \"sine\", \"raster\" or \"geo_raster\"");
  }
  if (kind == "sine") {
    r.allow_only({"kind", "a", "b", "c", "d", "e", "f", "g", "extent_km"}, " for kind \"sine\"");
    t.kind = TerrainKind::sine;
    t.sine.a = r.number("a");
    t.sine.b = r.number("b");
    t.sine.c = r.number("c");
    t.sine.d = r.number("d");
    t.sine.e = r.number("e");
    t.sine.f = r.number("f");
    t.sine.g = r.number("g");
    t.extent = read_extent(r.object("extent_km"));
  } else {
    r.allow_only({"kind", "path", "xy_to_km", "z_to_km", "allow_remote"}, " for kind \"raster\"");
    t.kind = TerrainKind::raster;
    std::filesystem::path p(r.string("path"));
    if (!p.empty() && p.is_relative() && !base_dir.empty() && base_dir != ".") {
      p = (std::filesystem::path(base_dir) / p).lexically_normal();
    }
    t.raster_path = p.string();
    t.raster.xy_to_km = r.number("xy_to_km");
    t.raster.z_to_km = r.number("z_to_km");
    if (r.find("allow_remote") != nullptr) t.raster.allow_remote = r.boolean("allow_remote");
  }
  return t;
}

Threats read_threats(const ObjectReader& r) {
  r.allow_only({"gaussian_peaks", "no_fly_cylinders"});
  const json& peaks = r.require("gaussian_peaks");
  const std::string path = r.child("gaussian_peaks");
  if (!peaks.is_array()) {
    throw InputError(path, quote_value(peaks),
                     std::string("expected an array, got ") + peaks.type_name());
  }
  Threats threats;
  for (std::size_t i = 0; i < peaks.size(); ++i) {
    ObjectReader p(peaks[i], path + "[" + std::to_string(i) + "]");
    p.allow_only({"h", "x0", "y0", "x1", "y1"});
    threats.gaussian_peaks.push_back(
        {p.number("h"), p.number("x0"), p.number("y0"), p.number("x1"), p.number("y1")});
  }
  // Optional (files written before no-fly zones existed stay valid); floor and ceiling optional.
  if (const json* cyl = r.find("no_fly_cylinders"); cyl != nullptr) {
    const std::string cpath = r.child("no_fly_cylinders");
    if (!cyl->is_array()) {
      throw InputError(cpath, quote_value(*cyl),
                       std::string("expected an array, got ") + cyl->type_name());
    }
    for (std::size_t i = 0; i < cyl->size(); ++i) {
      ObjectReader c((*cyl)[i], cpath + "[" + std::to_string(i) + "]");
      c.allow_only({"x_km", "y_km", "radius_km", "floor_km", "ceiling_km"});
      NoFlyCylinder z;
      z.x_km = c.number("x_km");
      z.y_km = c.number("y_km");
      z.radius_km = c.number("radius_km");
      if (c.find("floor_km") != nullptr) z.floor_km = c.number("floor_km");
      if (c.find("ceiling_km") != nullptr) z.ceiling_km = c.number("ceiling_km");
      threats.no_fly_cylinders.push_back(z);
    }
  }
  return threats;
}

Endpoint read_endpoint(const ObjectReader& r) {
  r.allow_only({"x_km", "y_km", "agl_km"});
  return {r.number("x_km"), r.number("y_km"), r.number("agl_km")};
}

LatticeSpec read_lattice(const ObjectReader& r) {
  r.allow_only({"n", "h_x_km", "h_y_km", "h_z_km", "lambda_y", "lambda_z"});
  LatticeSpec l;
  l.n = detail::read_plane_count(r);
  l.h_x_km = r.number("h_x_km");
  l.h_y_km = r.number("h_y_km");
  l.h_z_km = r.number("h_z_km");
  l.lambda_y = r.number("lambda_y");
  l.lambda_z = r.number("lambda_z");
  return l;
}

Constraints read_constraints(const ObjectReader& r) {
  r.allow_only({"min_segment_km", "max_turn_deg", "max_climb_deg", "max_dive_deg", "clearance_km",
                "z_max_km", "sampling_step_km"});
  Constraints c;
  c.min_segment_km = r.number("min_segment_km");
  c.max_turn_deg = r.number("max_turn_deg");
  c.max_climb_deg = r.number("max_climb_deg");
  // Optional: absent means the paper's single theta_2 (dive limit = climb limit).
  if (r.find("max_dive_deg") != nullptr) c.max_dive_deg = r.number("max_dive_deg");
  c.clearance_km = r.number("clearance_km");
  c.z_max_km = r.number("z_max_km");
  c.sampling_step_km = r.number("sampling_step_km");
  return c;
}

CostWeights read_cost(const ObjectReader& r) {
  r.allow_only({"w1", "w2"});
  return {r.number("w1"), r.number("w2")};
}

}  // namespace

nlohmann::ordered_json scenario_to_json(const Scenario& s) {
  if (s.geo) return detail::geo_scenario_to_json(s);
  // Keys in the order of the scenario file reference (docs/scenarios.md), not alphabetical.
  using json = nlohmann::ordered_json;
  json terrain;
  if (s.terrain.kind == TerrainKind::sine) {
    const SineTerrainParams& p = s.terrain.sine;
    const Extent& e = s.terrain.extent;
    terrain = {{"kind", "sine"},
               {"a", p.a},
               {"b", p.b},
               {"c", p.c},
               {"d", p.d},
               {"e", p.e},
               {"f", p.f},
               {"g", p.g},
               {"extent_km",
                {{"x_min", e.x_min_km},
                 {"x_max", e.x_max_km},
                 {"y_min", e.y_min_km},
                 {"y_max", e.y_max_km}}}};
  } else {
    terrain = {{"kind", "raster"},
               {"path", s.terrain.raster_path},
               {"xy_to_km", s.terrain.raster.xy_to_km},
               {"z_to_km", s.terrain.raster.z_to_km}};
    if (s.terrain.raster.allow_remote) terrain["allow_remote"] = true;
  }
  json peaks = json::array();
  for (const GaussianPeak& p : s.threats.gaussian_peaks) {
    peaks.push_back(
        {{"h", p.h_km}, {"x0", p.x0_km}, {"y0", p.y0_km}, {"x1", p.x1_km}, {"y1", p.y1_km}});
  }
  auto endpoint = [](const Endpoint& e) {
    return json{{"x_km", e.x_km}, {"y_km", e.y_km}, {"agl_km", e.agl_km}};
  };
  json threats = {{"gaussian_peaks", peaks}};
  if (!s.threats.no_fly_cylinders.empty()) {
    json cylinders = json::array();
    for (const NoFlyCylinder& z : s.threats.no_fly_cylinders) {
      json c = {{"x_km", z.x_km}, {"y_km", z.y_km}, {"radius_km", z.radius_km}};
      if (std::isfinite(z.floor_km)) c["floor_km"] = z.floor_km;
      if (std::isfinite(z.ceiling_km)) c["ceiling_km"] = z.ceiling_km;
      cylinders.push_back(c);
    }
    threats["no_fly_cylinders"] = cylinders;
  }
  const LatticeSpec& l = s.lattice;
  const Constraints& c = s.constraints;
  json constraints = {{"min_segment_km", c.min_segment_km},
                      {"max_turn_deg", c.max_turn_deg},
                      {"max_climb_deg", c.max_climb_deg},
                      {"clearance_km", c.clearance_km},
                      {"z_max_km", c.z_max_km},
                      {"sampling_step_km", c.sampling_step_km}};
  if (c.max_dive_deg) constraints["max_dive_deg"] = *c.max_dive_deg;
  return {{"name", s.name},
          {"terrain", terrain},
          {"threats", threats},
          {"start", endpoint(s.start)},
          {"target", endpoint(s.target)},
          {"lattice",
           {{"n", l.n ? json(*l.n) : json("auto")},
            {"h_x_km", l.h_x_km},
            {"h_y_km", l.h_y_km},
            {"h_z_km", l.h_z_km},
            {"lambda_y", l.lambda_y},
            {"lambda_z", l.lambda_z}}},
          {"constraints", constraints},
          {"cost", {{"w1", s.cost.w1}, {"w2", s.cost.w2}}}};
}

Scenario scenario_from_json(const nlohmann::json& j, const std::string& base_dir) {
  if (detail::is_geo_scenario_json(j)) {
    Scenario g = detail::geo_scenario_from_json(j, base_dir);
    g.validate();
    return g;
  }
  const ObjectReader root(j, "");
  // Checked before the keys: a misspelt kind ("geo-raster") would otherwise be reported as the
  // geo layout's keys ("frame") being unknown.
  if (const json* t = root.find("terrain"); t != nullptr && t->is_object()) {
    if (auto k = t->find("kind"); k != t->end() && !(*k == "sine" || *k == "raster")) {
      throw InputError("terrain.kind", quote_value(*k),
                       "unknown kind; known: \"sine\", \"raster\", \"geo_raster\"");
    }
  }
  root.allow_only(
      {"name", "terrain", "threats", "start", "target", "lattice", "constraints", "cost"});
  Scenario s;
  // Without a name the result files would claim the built-in default "paper" for a scenario
  // that may be nothing like it.
  s.name = root.find("name") != nullptr ? root.string("name") : "unnamed";
  s.terrain = read_terrain(root.object("terrain"), base_dir);
  s.threats = read_threats(root.object("threats"));
  s.start = read_endpoint(root.object("start"));
  s.target = read_endpoint(root.object("target"));
  s.lattice = read_lattice(root.object("lattice"));
  s.constraints = read_constraints(root.object("constraints"));
  s.cost = read_cost(root.object("cost"));
  s.validate();
  return s;
}

namespace {

// Parses with a callback that keeps the key path (for messages), counts the nesting depth and,
// when asked, refuses duplicate keys. nlohmann keeps the last of duplicate keys without a word;
// in a hand-edited scenario a duplicate is almost always an edit that did not take effect.
template <class Input>
json read_json_impl(Input&& input, const std::string& field, const JsonReadOptions& options) {
  std::vector<std::set<std::string>> keys_per_object;
  std::vector<std::string> path;  // one entry per open object ("key") or array ("[]")
  auto where = [&] {
    std::string out;
    for (const std::string& p : path) {
      if (p == "[]") {
        out += "[...]";
      } else if (!p.empty()) {
        out += (out.empty() ? "" : ".") + p;
      }
    }
    return out;
  };
  json::parser_callback_t cb = [&](int depth, json::parse_event_t event, json& parsed) {
    if (event == json::parse_event_t::object_start || event == json::parse_event_t::array_start) {
      if (depth >= kMaxJsonDepth) {
        const std::string at = where();
        throw InputError(field, at.empty() ? "" : "at " + at,
                         "JSON nested deeper than " + std::to_string(kMaxJsonDepth) + " levels");
      }
      const bool object = event == json::parse_event_t::object_start;
      if (object) keys_per_object.emplace_back();
      path.push_back(object ? "" : "[]");
    } else if (event == json::parse_event_t::object_end ||
               event == json::parse_event_t::array_end) {
      if (event == json::parse_event_t::object_end) keys_per_object.pop_back();
      path.pop_back();
    } else if (event == json::parse_event_t::key) {
      const auto& key = parsed.get_ref<const std::string&>();
      if (options.reject_duplicate_keys && !keys_per_object.back().insert(key).second) {
        throw InputError(field, "\"" + key + "\"", "duplicate key in the same object");
      }
      path.back() = key;
    }
    return true;
  };
  try {
    return json::parse(std::forward<Input>(input), cb,
                       /*allow_exceptions=*/!options.discard_syntax_errors);
  } catch (const json::out_of_range& e) {
    // 406: a number literal beyond the range of a double (1e999); the callback's path says
    // which key it belongs to.
    std::string what = e.what();
    std::string token;
    if (auto a = what.find('\''), b = what.rfind('\''); a != what.npos && b > a) {
      token = what.substr(a + 1, std::min<std::size_t>(b - a - 1, 40));
    }
    const std::string at = where();
    throw InputError(at.empty() ? field : at, token,
                     "number out of range: its magnitude exceeds the largest double (1.8e308)");
  } catch (const json::parse_error& e) {
    // e.what() is "[json.exception.parse_error.101] parse error at line L, column C: ...";
    // the bracketed id means nothing to a user, the position does. It quotes the bytes last
    // read, which may be binary.
    std::string what = e.what();
    if (auto pos = what.find("] "); what.rfind("[json.exception", 0) == 0 && pos != what.npos) {
      what = what.substr(pos + 2);
    }
    throw InputError(
        field, "",
        "invalid JSON: " + printable(what, 200) + " (byte " + std::to_string(e.byte) + ")");
  }
}

}  // namespace

json read_json(std::istream& in, const std::string& field, const JsonReadOptions& options) {
  return read_json_impl(in, field, options);
}

json read_json(const std::string& text, const std::string& field, const JsonReadOptions& options) {
  return read_json_impl(text, field, options);
}

namespace detail {

json read_json_file(const std::string& path, const std::string& field) {
  // Regular files only (a FIFO blocks, /dev/zero never ends), and a bounded size.
  const std::string text = read_file_capped(path, field);
  JsonReadOptions read;
  read.reject_duplicate_keys = true;
  return read_json(text, field + " " + printable(path), read);
}

}  // namespace detail

Scenario load_scenario_file(const std::string& path) {
  namespace fs = std::filesystem;
  std::error_code ec;
  if (fs::is_directory(path, ec)) throw InputError("scenario", path, "is a directory, not a file");
  const json j = detail::read_json_file(path, "scenario");
  const fs::path parent = fs::path(path).parent_path();
  Scenario s = scenario_from_json(j, parent.empty() ? "." : parent.string());
  if (j.find("name") == j.end()) s.name = fs::path(path).stem().string();
  return s;
}

Scenario scenario_preset(const std::string& name) {
  if (name == "paper") return Scenario::paper();
  throw InputError("preset", name, "known presets: paper");
}

}  // namespace uavplan
