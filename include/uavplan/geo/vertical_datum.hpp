// Vertical datums: what a height is measured from. A DEM's heights (terrain.vertical_datum) and a
// mission's altitudes (mission.altitude_datum) may sit on different surfaces: SRTM and DTED are
// heights above the EGM96 geoid (mean sea level), GNSS receivers and some autopilots use heights
// above the WGS 84 ellipsoid, and the two differ by the geoid height N (about -100 .. +85 m). The
// model plans in the DEM's datum; missions are converted at the edge, on the way out (export) and
// back in (eval), with one rule: h_ellipsoid = H_egm96 + N(lon, lat), N from PROJ's EGM96 grid.
#pragma once

#include <string>
#include <vector>

namespace uavplan {

// unstated: the scenario does not say (heights are used as the DEM gives them, and a mission is
// written in the same datum, whatever it is).
enum class VerticalDatum { unstated, egm96, ellipsoid };

const char* to_string(VerticalDatum datum);  // "unstated", "egm96", "ellipsoid"
// What the heights are above, in words ("the EGM96 geoid (mean sea level)", ...).
std::string describe(VerticalDatum datum);
// "egm96" or "ellipsoid" (case-sensitive); InputError naming field, the value and the allowed
// values otherwise (EGM2008 and others are refused: Debian's proj-data carries no grid for them).
VerticalDatum parse_vertical_datum(const std::string& text, const std::string& field);

// The PROJ grid of the EGM96 geoid (Debian package proj-data: /usr/share/proj/egm96_15.gtx).
inline constexpr const char* kEgm96Grid = "egm96_15.gtx";
inline constexpr const char* kEgm96GridPackage = "proj-data";

// Metres to add to heights stated in `from` to state them in `to`, at each lon/lat point (WGS 84
// degrees): N for egm96 -> ellipsoid, -N back, 0 when the two are the same (or either is
// unstated: nothing can be converted, and the scenario reader refuses a mission datum without a
// DEM datum). IoError (exit 5, a file the program needs) naming the grid and its package when PROJ
// cannot open the grid.
std::vector<double> vertical_shift_m(VerticalDatum from, VerticalDatum to,
                                     const std::vector<double>& lon_deg,
                                     const std::vector<double>& lat_deg);

}  // namespace uavplan
