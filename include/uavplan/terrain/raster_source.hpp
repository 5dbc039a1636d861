// Where a raster may come from. GDAL opens far more than local files: URLs (/vsicurl/,
// http://), cloud buckets (/vsis3/, /vsigs/, ...), stdin, database connection strings. A
// scenario that names one would make planning go to the network, so such paths are refused
// unless the scenario opts in (terrain.allow_remote). Local files must be regular files (a FIFO
// would block GDAL for ever), and an ESRI ASCII grid must be able to hold the cells its header
// declares before anything is allocated for them.
#pragma once

#include <string>

namespace uavplan {

// InputError (field "terrain.path") when path is not a local regular file, a /vsizip/,
// /vsigzip/ or /vsitar/ path into one, or (only with allow_remote) anything else GDAL opens.
void check_raster_source(const std::string& path, bool allow_remote);

}  // namespace uavplan
