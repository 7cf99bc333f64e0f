#include "perception/library_logging.h"

#include <pcl/console/print.h>

namespace ironkit {

void SetPclConsoleVerbose(bool verbose) {
  pcl::console::setVerbosityLevel(verbose ? pcl::console::L_INFO : pcl::console::L_ALWAYS);
}

}  // namespace ironkit
