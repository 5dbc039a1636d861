// MAVLink numbers shared by the mission writers and readers (mission_export.cpp,
// mission_import.cpp), with the names of the MAVLink common message set, so that what one writes
// the other reads by the same definition.
#pragma once

namespace uavplan::detail {

constexpr int kMavFrameGlobal = 0;             // MAV_FRAME_GLOBAL: altitude AMSL
constexpr int kMavFrameMission = 2;            // MAV_FRAME_MISSION: item without a position
constexpr int kMavFrameGlobalRelativeAlt = 3;  // MAV_FRAME_GLOBAL_RELATIVE_ALT: above home
constexpr int kMavFrameGlobalInt = 5;          // MAV_FRAME_GLOBAL_INT: AMSL, integer lat/lon
constexpr int kMavFrameGlobalRelativeAltInt = 6;
constexpr int kMavFrameGlobalTerrainAlt = 10;  // above the autopilot's terrain model
constexpr int kMavFrameGlobalTerrainAltInt = 11;

constexpr int kMavCmdNavWaypoint = 16;
constexpr int kMavCmdNavLoiterUnlim = 17;
constexpr int kMavCmdNavReturnToLaunch = 20;
constexpr int kMavCmdNavLand = 21;
constexpr int kMavCmdNavTakeoff = 22;
constexpr int kMavCmdDoChangeSpeed = 178;
constexpr int kMavCmdDoSetHome = 179;  // moves home: relative altitudes after it change meaning
constexpr int kMavCmdDoJump = 177;     // changes the item sequence: the flown path is not the list
constexpr int kMavCmdDoReposition = 192;  // moves the vehicle off the list
// MAV_CMD_NAV_* and the other position-changing commands are below this; above it are
// conditions and DO_ commands that do not move the vehicle (except the two above).
constexpr int kMavCmdFirstNonNav = 100;

// The CSV's altitude column, named by its datum (geo/vertical_datum.hpp): above mean sea level
// (EGM96, or the DEM's unstated datum) or above the WGS 84 ellipsoid.
constexpr const char* kCsvAltAmsl = "alt_amsl_m";
constexpr const char* kCsvAltEllipsoid = "alt_ellipsoid_m";

// MAV_TYPE and MAV_AUTOPILOT as QGroundControl writes them into a .plan's "mission" object.
constexpr int kMavTypeFixedWing = 1;
constexpr int kMavTypeQuadrotor = 2;
constexpr int kMavAutopilotArdupilot = 3;
constexpr int kMavAutopilotPx4 = 12;

// QGroundControl's AltitudeMode of a plan item: 1 relative to home, 2 AMSL.
constexpr int kQgcAltitudeRelative = 1;
constexpr int kQgcAltitudeAmsl = 2;

}  // namespace uavplan::detail
