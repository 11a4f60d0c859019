// The installed library from another project: the report's wing from ModelDefinition's defaults,
// its linear flutter speed from the eigenvalues of the state matrix.
//   consumer            prints the speed (m/s, 17 significant digits)
//   consumer EXPECTED   also returns 0 if it agrees with EXPECTED (m/s) to 1e-9, else 1
// Tolerance: both this search and the `linear` command's bisect the same growth rate to a
// bracket of 1e-12 relative (BracketingOptions), from different grids and ranges; 1e-9 leaves
// three orders of magnitude for the growth rate's rounding near its zero.
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <string>

#include "model/linear_stability.hpp"
#include "model/model_definition.hpp"

int main(int argc, char** argv) {
  const stallflutter::ModelDefinition wing;  // the defaults: the report's wing
  std::string why;
  if (!wing.Validate(&why)) {
    std::fprintf(stderr, "the default model is refused: %s\n", why.c_str());
    return 2;
  }
  const double ub = wing.semi_chord_m() * wing.torsion_frequency_rad_s();
  const stallflutter::FlutterSearch flutter = stallflutter::find_flutter_speed(wing, 0.05 * ub, 20.0 * ub);
  if (!flutter.found()) {
    std::fprintf(stderr, "no flutter point: %s\n", flutter.message.c_str());
    return 2;
  }
  std::printf("%.17g\n", flutter.speed_m_s);
  if (argc < 2) return 0;
  const double expected = std::strtod(argv[1], nullptr);
  const double difference = std::abs(flutter.speed_m_s - expected) / std::abs(expected);
  if (difference <= 1e-9) return 0;
  std::fprintf(stderr, "the flutter speed %.17g m/s differs from %s m/s by %.3g (relative)\n", flutter.speed_m_s,
               argv[1], difference);
  return 1;
}
