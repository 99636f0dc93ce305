#include "core/run_overrides.h"

#include <cmath>
#include <cstdio>

#include "core/config_error.h"

namespace ecovil::core {

namespace {

std::string Number(double v) {
  char buf[64];
  std::snprintf(buf, sizeof buf, "%.17g", v);
  return buf;
}

}  // namespace

void CheckRunOverrides(const RunOverrides& o, const std::string& source, OverrideNaming naming) {
  const bool cli = naming == OverrideNaming::kCommandLine;
  const std::string seed_key = cli ? "--seed" : "seed";
  const std::string ego_key = cli ? "--ego-controller" : "ego_controller";
  const std::string range_key = cli ? "--v2i-range" : "v2i_range_m";
  const std::string ids_key = cli ? "--automated-ids" : "automated_ids";
  const std::string none_key = cli ? "--no-automated" : "no_automated";
  if (o.seed && (*o.seed < 0 || *o.seed > static_cast<long long>(kMaxSeed))) {
    throw ConfigError(source, seed_key,
                      std::to_string(*o.seed) + " is not in 0 .. " + std::to_string(kMaxSeed));
  }
  if (o.ego_controller && !ParseDriverKind(*o.ego_controller)) {
    throw ConfigError(
        source, ego_key,
        "unknown controller '" + *o.ego_controller + "' (hv, av, cav, cav-q, cav-fuel or glosa)");
  }
  // Written as !(in range) so that NaN, which fails every comparison, is refused too.
  if (o.v2i_range_m && !(*o.v2i_range_m >= 0.0 && *o.v2i_range_m <= kMaxV2iRange_m)) {
    throw ConfigError(
        source, range_key,
        Number(*o.v2i_range_m) + " is not a number in 0 .. " + Number(kMaxV2iRange_m));
  }
  if (o.no_automated && o.automated_ids && !o.automated_ids->empty()) {
    throw ConfigError(source, none_key, "excludes " + ids_key);
  }
}

void ApplyRunOverrides(const RunOverrides& o, Scenario* sc, const std::string& source,
                       OverrideNaming naming) {
  CheckRunOverrides(o, source, naming);  // everything is checked before anything is applied
  if (o.seed) sc->seed = static_cast<std::uint32_t>(*o.seed);
  if (o.ego_controller) sc->ego_kind = *ParseDriverKind(*o.ego_controller);
  if (o.v2i_range_m) sc->v2i_range_m = *o.v2i_range_m;
  if (o.no_automated) sc->automated_ids.clear();
  if (o.automated_ids) sc->automated_ids = *o.automated_ids;
}

Scenario LoadScenarioWithOverrides(const std::string& file, const RunOverrides& o,
                                   const std::string& source, OverrideNaming naming) {
  Scenario sc = LoadScenario(file, o.set);
  ApplyRunOverrides(o, &sc, source, naming);
  ValidateScenario(sc);
  return sc;
}

}  // namespace ecovil::core
