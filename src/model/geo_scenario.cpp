// The names of the geo scenario's enumerations, as the scenario file spells them. The geo
// types sit below Scenario (scenario.hpp includes geo_scenario.hpp, never the reverse); their
// per-field rules are Scenario::validate's (scenario.cpp), the conversion to km geo_resolve's.
#include "uavplan/model/geo_scenario.hpp"

#include <cmath>

namespace uavplan {

const char* to_string(StageAxis axis) {
  switch (axis) {
    case StageAxis::s_to_t:
      return "s_to_t";
    case StageAxis::east:
      return "east";
  }
  return "?";
}

const char* to_string(ClearanceCheck check) {
  switch (check) {
    case ClearanceCheck::certified:
      return "certified";
    case ClearanceCheck::sampled:
      return "sampled";
  }
  return "?";
}

const char* to_string(AltitudeRef ref) {
  switch (ref) {
    case AltitudeRef::agl:
      return "agl";
    case AltitudeRef::amsl:
      return "amsl";
  }
  return "?";
}

const char* to_string(VehicleType type) {
  switch (type) {
    case VehicleType::multirotor:
      return "multirotor";
    case VehicleType::fixed_wing:
      return "fixed_wing";
  }
  return "?";
}

const char* to_string(Firmware firmware) {
  switch (firmware) {
    case Firmware::px4:
      return "px4";
    case Firmware::ardupilot:
      return "ardupilot";
  }
  return "?";
}

double VehicleSpec::flight_radius_m() const {
  if (!flight) return 0.0;
  if (flight->acceptance_radius_m) return *flight->acceptance_radius_m;
  if (flight->turn_radius_m) return *flight->turn_radius_m;
  const double bank = flight->bank_deg.value_or(0.0) * M_PI / 180.0;
  return cruise_speed_mps * cruise_speed_mps / (kGravityMps2 * std::tan(bank));
}

}  // namespace uavplan
