#include "core/scenario.h"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <regex>

#include "core/config_error.h"
#include "test_dirs.h"
#include "testing/text.h"

namespace ecovil::core {
namespace {

using ::testing::HasSubstr;

constexpr auto ReadFile = &ecovil::testing::ReadText;

// Per process: ctest -j runs these tests in parallel processes that must not share files.
std::string WriteTemp(const std::string& name, const std::string& text) {
  static const std::string dir = ecovil::testing::FreshTestDir("scenario_test");
  std::filesystem::create_directories(dir);
  const std::string path = dir + "/" + name;
  std::ofstream(path) << text;
  return path;
}

const std::string kPeachtree = std::string(ECOVIL_SOURCE_DIR) + "/scenarios/peachtree.yaml";
const std::string kSynthetic = std::string(ECOVIL_SOURCE_DIR) + "/scenarios/synthetic.yaml";

// Loads the Peachtree file with one textual substitution and returns the error message.
std::string ErrorAfterEdit(const std::string& from, const std::string& to) {
  std::string text = ReadFile(kPeachtree);
  const auto pos = text.find(from);
  EXPECT_NE(pos, std::string::npos) << from;
  text.replace(pos, from.size(), to);
  const std::string path = WriteTemp("edited.yaml", text);
  try {
    (void)LoadScenario(path);
  } catch (const ConfigError& e) {
    EXPECT_EQ(e.file(), path);
    return e.what();
  }
  ADD_FAILURE() << "no error for edit " << from << " -> " << to;
  return "";
}

TEST(ScenarioLoader, LoadsPeachtreeWithTheTimingTable) {
  const Scenario s = LoadScenario(kPeachtree);
  EXPECT_EQ(s.name, "peachtree");
  EXPECT_DOUBLE_EQ(s.start_signal.position_m, 170.0);
  EXPECT_DOUBLE_EQ(s.stop_sign_m, 1420.0);
  ASSERT_EQ(s.signals.size(), 4u);
  EXPECT_DOUBLE_EQ(s.signals[0].position_m, 460.0);
  EXPECT_DOUBLE_EQ(s.signals[3].cycle_s, 93.0);
  EXPECT_DOUBLE_EQ(s.StartGreenTime(), 35.0);
  EXPECT_NEAR(s.WindowEndPosition(), 170.0 + 0.99 * 1250.0, 1e-9);
  EXPECT_EQ(s.virtual_vehicles, 13);
  EXPECT_DOUBLE_EQ(s.w99.cc1_s, 0.90);  // Vissim defaults
  EXPECT_DOUBLE_EQ(s.w99.cc0_m, 1.50);
}

TEST(ScenarioLoader, SyntheticOnsetsAreShiftedByTheTimeBase) {
  const Scenario s = LoadScenario(kSynthetic);
  EXPECT_DOUBLE_EQ(s.StartGreenTime(), 40.0);
  // Table: signal 1 first green 57 s after the start signal turns green.
  EXPECT_DOUBLE_EQ(s.signals[0].green_onset_s, 97.0);
  EXPECT_EQ(s.signals[0].StateAt(97.0), LightState::kGreen);
  EXPECT_EQ(s.signals[0].StateAt(96.9), LightState::kRed);
  EXPECT_EQ(s.signals[0].StateAt(97.0 + 46.0), LightState::kAmber);
  EXPECT_EQ(s.signals[0].StateAt(97.0 + 51.0), LightState::kRed);
  EXPECT_EQ(s.signals[0].StateAt(97.0 - 90.0 + 1.0),
            LightState::kGreen);  // the -33 s onset of the table
  // The start signal is red from t = 0 until it turns green.
  EXPECT_EQ(s.start_signal.StateAt(0.0), LightState::kRed);
  EXPECT_EQ(s.start_signal.StateAt(39.9), LightState::kRed);
}

TEST(ScenarioLoader, PartialAutomationIsCavWithRangeAndAvWithout) {
  Scenario s = LoadScenario(kPeachtree);
  s.automated_ids = {1, 11};
  EXPECT_EQ(s.VirtualKind(1), DriverKind::kConnectedAutomated);
  EXPECT_EQ(s.VirtualKind(2), DriverKind::kHuman);
  s.v2i_range_m = 0.0;
  EXPECT_EQ(s.VirtualKind(11), DriverKind::kAutomated);
}

TEST(ScenarioLoader, AutomatedControllerFixesWhatTheAutomatedVehiclesRun) {
  Scenario s = LoadScenario(
      kPeachtree, {"traffic.automated_controller=cav-q", "traffic.automated_ids=[1, 11]"});
  EXPECT_EQ(s.automated_controller, DriverKind::kConnectedAutomatedQueue);
  EXPECT_EQ(s.VirtualKind(11), DriverKind::kConnectedAutomatedQueue);
  EXPECT_EQ(s.VirtualKind(2), DriverKind::kHuman);
  EXPECT_TRUE(IsConnected(s.VirtualKind(1)));
  EXPECT_EQ(ParseDriverKind("cav-q"), DriverKind::kConnectedAutomatedQueue);
  EXPECT_STREQ(ToString(DriverKind::kConnectedAutomatedQueue), "cav-q");
  EXPECT_FALSE(LoadScenario(kPeachtree).automated_controller.has_value());  // auto
  EXPECT_THROW((void)LoadScenario(kPeachtree, {"traffic.automated_controller=hv"}), ConfigError);
  EXPECT_THROW((void)LoadScenario(kPeachtree, {"traffic.automated_controller=bus"}), ConfigError);
}

TEST(ControllersSection, LoadsDefaultsAndOverrides) {
  const Scenario s = LoadScenario(kPeachtree);
  EXPECT_DOUBLE_EQ(s.v2i_range_m, 300.0);
  EXPECT_DOUBLE_EQ(s.controllers.av_time_headway_s, 1.0);
  EXPECT_EQ(s.controllers.cav_tuning, "auto");
  const Scenario o = LoadScenario(kPeachtree, {"controllers.av.time_headway_s=0", "controllers.cav.tuning=upstream",
                                               "controllers.v2i_range_m=600"});
  EXPECT_DOUBLE_EQ(o.controllers.av_time_headway_s, 0.0);
  EXPECT_EQ(o.controllers.cav_tuning, "upstream");
  EXPECT_DOUBLE_EQ(o.v2i_range_m, 600.0);
  const Scenario c = LoadScenario(kPeachtree, {"controllers.cav.tuning=custom",
                                               "controllers.cav.custom_tuning={r_des: 0.8, dt_des_s: 3, dt_fea_s: 4}"});
  EXPECT_DOUBLE_EQ(c.controllers.cav_custom_tuning.dt_fea_s, 4.0);
}

TEST(ControllersSection, RejectsBadValuesNamingTheKey) {
  auto error = [](const std::vector<std::string>& overrides) {
    try {
      (void)LoadScenario(kPeachtree, overrides);
    } catch (const ConfigError& e) {
      return std::string(e.what());
    }
    return std::string("no error");
  };
  EXPECT_THAT(error({"controllers.av.time_headway_s=-1"}), HasSubstr("controllers.av.time_headway_s"));
  EXPECT_THAT(error({"controllers.cav.tuning=fast"}), HasSubstr("unknown tuning 'fast'"));
  EXPECT_THAT(error({"controllers.cav.tuning=custom"}), HasSubstr("custom_tuning"));
  EXPECT_THAT(error({"controllers.cav.typo=1"}), HasSubstr("controllers.cav.typo: unknown key"));
  EXPECT_THAT(error({"controllers.av.time_headway_s=abc"}), HasSubstr("cannot read 'abc'"));
  EXPECT_THAT(error({"traffic.v2i_range_m=100"}), HasSubstr("given twice"));
  EXPECT_THAT(error({"no_equals_sign"}), HasSubstr("expected key=value"));
  EXPECT_THAT(error({"name.inner=1"}), HasSubstr("not a mapping"));
}

// Writes the resolved document (config.json's "scenario") and loads it back.
Scenario RoundTrip(const Scenario& s, const std::string& name) {
  const std::string path = WriteTemp(name + ".resolved.json", ScenarioToJson(s));
  Scenario back = LoadScenario(path);
  back.source_file = s.source_file;
  return back;
}

// Issue 22: the fuel-aware CAV is a kind of its own, accepted wherever cav is (ego, the automated
// vehicles' controller) and connected; a misspelt kind is refused with the list that names it.
TEST(ScenarioLoader, CavFuelIsAConnectedKindThatRoundTrips) {
  EXPECT_EQ(ParseDriverKind("cav-fuel"), DriverKind::kConnectedAutomatedFuel);
  EXPECT_STREQ(ToString(DriverKind::kConnectedAutomatedFuel), "cav-fuel");
  EXPECT_TRUE(IsConnected(DriverKind::kConnectedAutomatedFuel));
  EXPECT_FALSE(IsHumanDriven(DriverKind::kConnectedAutomatedFuel));
  const Scenario s = LoadScenario(
      kPeachtree, {"traffic.ego_controller=cav-fuel", "traffic.automated_controller=cav-fuel",
                   "traffic.automated_ids=[1, 11]"});
  EXPECT_EQ(s.ego_kind, DriverKind::kConnectedAutomatedFuel);
  EXPECT_EQ(s.VirtualKind(11), DriverKind::kConnectedAutomatedFuel);
  EXPECT_EQ(s.VirtualKind(2), DriverKind::kHuman);
  const std::string json = ScenarioToJson(s);
  EXPECT_THAT(json, HasSubstr("\"ego_controller\": \"cav-fuel\""));
  const Scenario back = RoundTrip(s, "cav_fuel");
  EXPECT_TRUE(back == s) << json;
  // Refused as cav is: hv is no automated controller, a misspelling no kind at all.
  EXPECT_THROW((void)LoadScenario(kPeachtree, {"traffic.automated_controller=hv"}), ConfigError);
  for (const char* key : {"traffic.ego_controller", "traffic.automated_controller"}) {
    try {
      (void)LoadScenario(kPeachtree, {std::string(key) + "=cav_fuel"});
      ADD_FAILURE() << key << "=cav_fuel was accepted";
    } catch (const ConfigError& e) {
      EXPECT_THAT(e.what(), HasSubstr("unknown controller 'cav_fuel'")) << key;
      EXPECT_THAT(e.what(), HasSubstr("cav-q, cav-fuel or glosa")) << key;
    }
  }
}

// Issue 13: the loader and the resolved-config writer listed the fields twice by hand, and the
// writer dropped output: and vil:. One field list drives both: every scenario of scenarios/
// comes back equal, field for field.
TEST(ScenarioFieldList, EveryScenarioRoundTripsThroughTheResolvedDocument) {
  int loaded = 0;
  for (const auto& entry :
       std::filesystem::directory_iterator(std::string(ECOVIL_SOURCE_DIR) + "/scenarios")) {
    const std::string file = entry.path().filename().string();
    if (entry.path().extension() != ".yaml" || file.rfind("matrix", 0) == 0)
      continue;  // matrices are not scenarios
    const Scenario s = LoadScenario(entry.path().string());
    const Scenario back = RoundTrip(s, file);
    EXPECT_TRUE(back == s) << file << "\nwritten:\n"
                           << ScenarioToJson(s) << "\nreloaded:\n"
                           << ScenarioToJson(back);
    ++loaded;
  }
  EXPECT_GE(loaded, 3);
}

// Defaults round-trip trivially; this scenario moves every optional key off its default, so a
// field the writer forgot would come back with its default and differ.
TEST(ScenarioFieldList, EveryKeyOffItsDefaultRoundTrips) {
  const Scenario s = LoadScenario(
      kSynthetic,
      {"step_ms=50", "max_steps=200000", "road.after_stop_m=40", "traffic.automated_ids=[2, 3]",
       "traffic.vehicle_length_m=5", "traffic.queue_spacing_m=7.75",
       "traffic.human_parameters=sumo",
       "traffic.human_heterogeneity={speed_factor_sd: 0.05, cc0_sd_m: 0.2, cc1_sd_s: 0.1}",
       "controllers.stop_sign_wait_s=1.5",
       "controllers.av={time_headway_s: 0.5, accel_weight: 400, gap_weight: 2, reference_gap_m: 3, "
       "min_gap_m: 2.5}",
       "controllers.cav={tuning: custom, custom_tuning: {r_des: 0.7, dt_des_s: 4, dt_fea_s: 15}, "
       "traffic_perception_m: 150, time_gap_s: 1.4, standstill_gap_m: 2.5, "
       "stop_comfort_decel_mps2: 2.5}",
       "fuel.sumo_emission_class=HBEFA3/PC_G_EU4",
       "output={dir: runs/elsewhere, fcd: false, fcd_gzip: true, tripinfo: false, trajectories: "
       "false, plot: false}",
       "vil={track_offset_x_m: 12.5, track_offset_y_m: -3, track_rotation_deg: 45, "
       "surroundings_range_m: 150}"});
  EXPECT_EQ(s.output.dir, "runs/elsewhere");
  EXPECT_EQ(s.controllers.cav_tuning, "custom");
  EXPECT_DOUBLE_EQ(s.w99.cc0_m, W99Parameters::Sumo().cc0_m);
  const Scenario back = RoundTrip(s, "every_key");
  EXPECT_TRUE(back == s) << "written:\n"
                         << ScenarioToJson(s) << "\nreloaded:\n"
                         << ScenarioToJson(back);
  // The written document names every section, output: and vil: included.
  const std::string json = ScenarioToJson(s);
  for (const char* key : {"\"road\"", "\"traffic\"", "\"human_heterogeneity\"", "\"controllers\"",
                          "\"custom_tuning\"", "\"fuel\"", "\"output\"", "\"fcd_gzip\"", "\"vil\"",
                          "\"surroundings_range_m\""}) {
    EXPECT_THAT(json, HasSubstr(key));
  }
}

// The field list states the ranges: the loader names the key as it was written, ValidateScenario
// (a scenario built in code) names it in its current place.
TEST(ScenarioFieldList, AnOutOfRangeValueOrUnknownKeyIsNamedByTheLoaderAndByValidate) {
  EXPECT_THAT(ErrorAfterEdit("  stop_sign_m: 1420\n", "  stop_sign_m: 1420\n  lane: 2\n"),
              HasSubstr("road.lane: unknown key"));
  EXPECT_THAT(ErrorAfterEdit("  stop_sign_m: 1420\n", "  stop_sign_m: 1420\n  lanes: 5\n"),
              HasSubstr("road.lanes: 5 outside 1 .. 4"));
  EXPECT_THAT(ErrorAfterEdit("seed: 1\n", "seed: 1\nmax_steps: 0\n"),
              HasSubstr("max_steps: 0 outside 1 .. 10000000"));
  EXPECT_THAT(ErrorAfterEdit("vehicle_length_m: 4.5", "vehicle_length_m: 25"),
              HasSubstr("traffic.vehicle_length_m: 25 outside (1, 20)"));
  Scenario s = LoadScenario(kPeachtree);
  s.controllers.av_accel_weight = 0.0;
  try {
    ValidateScenario(s);
    ADD_FAILURE() << "accepted accel_weight 0";
  } catch (const ConfigError& e) {
    EXPECT_EQ(e.key(), "controllers.av.accel_weight");
    EXPECT_EQ(e.problem(), "0 outside (0, 1e+06]");
  }
  s = LoadScenario(kPeachtree);
  s.vil.surroundings_range_m = std::nan("");
  try {
    ValidateScenario(s);
    ADD_FAILURE() << "accepted a NaN range";
  } catch (const ConfigError& e) {
    EXPECT_EQ(e.key(), "vil.surroundings_range_m");
    EXPECT_EQ(e.problem(), "must be a finite number");
  }
}

TEST(HumanDrivers, DifferBySeedAreStableByIdAndStayInTheirStatedBounds) {
  Scenario s = LoadScenario(kSynthetic);
  const auto a = DrawHumanDrivers(s);
  ASSERT_EQ(a.size(), 14u);  // 13 virtual humans and the HV ego
  for (const auto& d : a) {
    EXPECT_GE(d.speed_factor, 1.0 - 2 * s.human_heterogeneity.speed_factor_sd - 1e-12);
    EXPECT_LE(d.speed_factor, 1.0 + 2 * s.human_heterogeneity.speed_factor_sd + 1e-12);
    EXPECT_NEAR(d.cc0_m, s.w99.cc0_m, 2 * s.human_heterogeneity.cc0_sd_m + 1e-12);
    EXPECT_NEAR(d.cc1_s, s.w99.cc1_s, 2 * s.human_heterogeneity.cc1_sd_s + 1e-12);
  }
  EXPECT_NE(a[0].speed_factor, a[1].speed_factor);
  // Same seed, vehicle 1 automated: the other humans keep their parameters.
  s.automated_ids = {1};
  const auto b = DrawHumanDrivers(s);
  ASSERT_EQ(b.size(), 13u);
  EXPECT_EQ(b[0].vehicle_id, "2");
  EXPECT_DOUBLE_EQ(b[0].speed_factor, a[1].speed_factor);
  s.seed = 2;
  EXPECT_NE(DrawHumanDrivers(s)[0].speed_factor, b[0].speed_factor);
  // All sd = 0: clones of the parameter set.
  s.human_heterogeneity = {0.0, 0.0, 0.0};
  for (const auto& d : DrawHumanDrivers(s)) {
    EXPECT_DOUBLE_EQ(d.speed_factor, 1.0);
    EXPECT_DOUBLE_EQ(d.cc1_s, s.w99.cc1_s);
  }
}

TEST(ScenarioLoader, RejectsUnknownKeyNamingIt) {
  EXPECT_THAT(ErrorAfterEdit("  after_stop_m: 30", "  after_stop_m: 30\n  lane: 2"),
              HasSubstr("road.lane: unknown key"));
  EXPECT_THAT(ErrorAfterEdit("green_s: 26,", "green_s: 26, greeen_s: 3,"), HasSubstr("signals[0].greeen_s: unknown key"));
}

TEST(ScenarioLoader, RejectsMissingField) {
  EXPECT_THAT(ErrorAfterEdit("  stop_sign_m: 1420\n", ""), HasSubstr("road.stop_sign_m: missing required key"));
  EXPECT_THAT(ErrorAfterEdit("seed: 1\n", ""), HasSubstr("seed: missing required key"));
}

TEST(ScenarioLoader, RejectsOverlappingSignals) {
  EXPECT_THAT(ErrorAfterEdit("position_m: 620", "position_m: 465"), HasSubstr("overlaps or is out of order"));
}

TEST(ScenarioLoader, RejectsOutOfOrderSignals) {
  EXPECT_THAT(ErrorAfterEdit("position_m: 780", "position_m: 500"), HasSubstr("signals[2].position_m"));
}

TEST(ScenarioLoader, RejectsNegativeDuration) {
  EXPECT_THAT(ErrorAfterEdit("amber_s: 3, red_s: 66", "amber_s: -3, red_s: 72"),
              HasSubstr("signals[0].amber_s: negative duration"));
}

TEST(ScenarioLoader, RejectsCycleThatDoesNotAddUp) {
  EXPECT_THAT(ErrorAfterEdit("cycle_s: 95, green_s: 26", "cycle_s: 96, green_s: 26"),
              HasSubstr("signals[0].cycle_s: cycle 96"));
}

TEST(ScenarioLoader, RejectsWrongTypeNamingTheValue) {
  EXPECT_THAT(ErrorAfterEdit("speed_limit_mps: 17.8", "speed_limit_mps: fast"),
              HasSubstr("road.speed_limit_mps: cannot read 'fast' as a number"));
  EXPECT_THAT(ErrorAfterEdit("ego_controller: hv", "ego_controller: robot"), HasSubstr("unknown controller 'robot'"));
}

TEST(ScenarioLoader, RejectsSignalAfterStopSign) {
  EXPECT_THAT(ErrorAfterEdit("stop_sign_m: 1420", "stop_sign_m: 1030"), HasSubstr("road.stop_sign_m"));
}

TEST(ScenarioLoader, RejectsTooLittleQueueStorage) {
  EXPECT_THAT(ErrorAfterEdit("position_m: 170", "position_m: 60"), HasSubstr("queue storage"));
}

TEST(ScenarioLoader, RejectsAFileThatIsNotYaml) {
  const std::string path = WriteTemp("broken.yaml", "name: [unclosed\n  seed: {\n");
  try {
    (void)LoadScenario(path);
    FAIL();
  } catch (const ConfigError& e) {
    EXPECT_THAT(std::string(e.what()), HasSubstr("not valid YAML"));
    EXPECT_THAT(std::string(e.what()), HasSubstr(path));
  }
  const std::string scalar = WriteTemp("scalar.yaml", "just a string\n");
  EXPECT_THROW((void)LoadScenario(scalar), ConfigError);
  EXPECT_THROW((void)LoadScenario("/nonexistent/x.yaml"), ConfigError);
}


// ---- issue 10: strict YAML, stated ranges, names ------------------------------------------------

TEST(ScenarioLoader, RejectsDuplicateKeysAtAnyLevel) {
  EXPECT_THAT(ErrorAfterEdit("seed: 1\n", "seed: 1\nseed: 2\n"), HasSubstr("seed: duplicate key"));
  EXPECT_THAT(ErrorAfterEdit("  stop_sign_m: 1420\n", "  stop_sign_m: 1420\n  stop_sign_m: 1500\n"),
              HasSubstr("road.stop_sign_m: duplicate key"));
  EXPECT_THAT(ErrorAfterEdit("green_s: 26,", "green_s: 26, green_s: 27,"),
              HasSubstr("signals[0].green_s: duplicate key"));
}

TEST(ScenarioLoader, RejectsNullValuesInsteadOfTakingTheDefault) {
  EXPECT_THAT(ErrorAfterEdit("max_duration_s: 600\n", "max_duration_s: ~\n"),
              HasSubstr("max_duration_s: has no value (null)"));
  EXPECT_THAT(ErrorAfterEdit("  after_stop_m: 30", "  after_stop_m:"), HasSubstr("road.after_stop_m: has no value"));
}

TEST(ScenarioLoader, RejectsASecondDocumentADirectoryAndNonScalarKeysNamingTheFile) {
  EXPECT_THAT(ErrorAfterEdit("seed: 1\n", "seed: 1\n---\nname: other\n"), HasSubstr("more than one YAML document"));
  EXPECT_THAT(ErrorAfterEdit("seed: 1\n", "seed: 1\n[a, b]: 3\n"), HasSubstr("a key must be a plain scalar"));
  const std::string dir = std::filesystem::path(WriteTemp("x", "")).parent_path().string();
  try {
    (void)LoadScenario(dir);
    FAIL();
  } catch (const ConfigError& e) {
    EXPECT_EQ(e.file(), dir);
    EXPECT_THAT(std::string(e.what()), HasSubstr("not a regular file"));
  }
  EXPECT_THROW((void)LoadScenario("/dev/zero"), ConfigError);
}

// Found by tests/fuzz/fuzz_scenario: YAML::LoadAll loops for ever on a lone ",".
TEST(ScenarioLoader, InputThatStallsYamlCppsDocumentLoopIsAPromptError) {
  for (const char* text : {",", "a: 1\n---\n,\n", "name: x\n---\n,,\n"}) {
    EXPECT_THROW((void)LoadScenario(WriteTemp("stall.yaml", text)), ConfigError) << text;
  }
}

TEST(ScenarioLoader, RejectsNumbersOutsideTheirStatedRanges) {
  EXPECT_THAT(ErrorAfterEdit("cycle_s: 95, green_s: 26, amber_s: 3, red_s: 66",
                             "cycle_s: 1e15, green_s: 26, amber_s: 3, red_s: 999999999999971"),
              HasSubstr("signals[0].cycle_s: 1e+15 s is longer than an hour"));
  EXPECT_THAT(ErrorAfterEdit("stop_sign_m: 1420", "stop_sign_m: 1e300"), HasSubstr("road.stop_sign_m: 1e+300 outside"));
  EXPECT_THAT(ErrorAfterEdit("  network_start_m: 0", "  network_start_m: -99000"), HasSubstr("more than 100 km"));
  EXPECT_THAT(ErrorAfterEdit("max_duration_s: 600\n", "max_duration_s: 1e12\n"), HasSubstr("max_duration_s: 1e+12 outside"));
  EXPECT_THAT(ErrorAfterEdit("max_duration_s: 600\n", "max_duration_s: 1e-9\n"), HasSubstr("shorter than one step"));
  EXPECT_THAT(ErrorAfterEdit("seed: 1\n", "seed: 4294967296\n"), HasSubstr("seed: 4294967296 outside 0 .. 2147483647"));
  EXPECT_THAT(ErrorAfterEdit("seed: 1\n", "seed: 2147483648\n"), HasSubstr("seed: 2147483648 outside"));
  EXPECT_THAT(ErrorAfterEdit("seed: 1\n", "seed: -1\n"), HasSubstr("seed: -1 outside"));
  EXPECT_THAT(ErrorAfterEdit("v2i_range_m: 300", "v2i_range_m: .nan"),
              HasSubstr("controllers.v2i_range_m: must be a finite"));
  EXPECT_THAT(ErrorAfterEdit("v2i_range_m: 300", "v2i_range_m: 1e6"),
              HasSubstr("controllers.v2i_range_m: 1e+06 outside"));
  EXPECT_THAT(ErrorAfterEdit("green_onset_s: 3}", "green_onset_s: 1e9}"), HasSubstr("signals[0].green_onset_s"));
}

TEST(ScenarioLoader, CapsTheStepCountUnlessRaisedExplicitly) {
  // 600 s at 1 ms = 600 000 steps.
  EXPECT_THAT(ErrorAfterEdit("step_ms: 100\n", "step_ms: 1\n"),
              HasSubstr("600000 steps, more than max_steps 100000"));
  std::string text = ReadFile(kPeachtree);
  text.replace(text.find("step_ms: 100\n"), 13, "step_ms: 1\nmax_steps: 600000\n");
  const Scenario s = LoadScenario(WriteTemp("raised.yaml", text));
  EXPECT_EQ(s.max_steps, 600000);
  EXPECT_EQ(s.step_ms, 1);
  EXPECT_THAT(ErrorAfterEdit("seed: 1\n", "seed: 1\nmax_steps: 0\n"), HasSubstr("max_steps: 0 outside"));
}

TEST(ScenarioLoader, NamesThatReachSumoUseTheStatedCharacterSet) {
  EXPECT_THAT(ErrorAfterEdit("sumo_emission_class: PHEMlight5/PC_EU4_G",
                             "sumo_emission_class: 'PHEMlight5/PC_EU4_G\" actionStepLength=\"1.0'"),
              HasSubstr("fuel.sumo_emission_class: 'PHEMlight5/PC_EU4_G\" actionStepLength=\"1.0' has a character"));
  EXPECT_THAT(ErrorAfterEdit("{id: s1,", "{id: 's\"1',"), HasSubstr("signals[0].id"));
  EXPECT_THAT(ErrorAfterEdit("{id: s1,", "{id: 's<1&',"), HasSubstr("has a character outside"));
  EXPECT_THAT(ErrorAfterEdit("{id: s1,", "{id: 's 1',"), HasSubstr("has a character outside"));
  EXPECT_THAT(ErrorAfterEdit("name: peachtree", "name: 'peach -->tree'"), HasSubstr("name: 'peach -->tree'"));
  EXPECT_THAT(ErrorAfterEdit("  dir: runs/peachtree", "  dir: 'runs/a,b'"), HasSubstr("output.dir"));
}

TEST(ScenarioLoader, ChecksTheFirstSignalForDuplicatesAndRejectsReservedIds) {
  EXPECT_THAT(ErrorAfterEdit("{id: s1,", "{id: start,"), HasSubstr("signals[0].id: duplicate id 'start'"));
  EXPECT_THAT(ErrorAfterEdit("{id: s2,", "{id: s1,"), HasSubstr("signals[1].id: duplicate id 's1'"));
  for (const char* reserved : {"road_start", "stop_sign", "road_end"}) {
    EXPECT_THAT(ErrorAfterEdit("{id: s1,", std::string("{id: ") + reserved + ","), HasSubstr("is reserved"))
        << reserved;
  }
  EXPECT_THAT(ErrorAfterEdit("automated_ids: []", "automated_ids: [1, 1]"), HasSubstr("id 1 listed twice"));
}

}  // namespace
}  // namespace ecovil::core

namespace ecovil::core {
namespace {

// Issue 24 item 17: an unknown emission class failed only inside SUMO, with SUMO's text.
TEST(ScenarioLoader, AnUnknownSumoEmissionClassIsAnErrorAtLoad) {
  for (const char* bad :
       {"PHEMlight5/PC_EU4_X", "HBEFA3/PC_G_EU9", "HBEFA9/PC", "PC_G_EU4", "Energy/x"}) {
    EXPECT_THAT(ErrorAfterEdit("sumo_emission_class: PHEMlight5/PC_EU4_G",
                               std::string("sumo_emission_class: ") + bad),
                HasSubstr(std::string("fuel.sumo_emission_class: '") + bad + "'"))
        << bad;
  }
  EXPECT_THAT(ErrorAfterEdit("sumo_emission_class: PHEMlight5/PC_EU4_G",
                             "sumo_emission_class: PHEMlight5/PC_EU4_X"),
              HasSubstr("available: "));
  for (const char* good :
       {"HBEFA3/PC_G_EU4", "PHEMlight/PC_G_EU4", "PHEMlight5/PC_EU4_D_MW", "Zero"}) {
    std::string text = ReadFile(kPeachtree);
    text.replace(text.find("PHEMlight5/PC_EU4_G"), 19, good);
    EXPECT_NO_THROW((void)LoadScenario(WriteTemp("emission.yaml", text))) << good;
  }
}

// Issue 24 item 17: netconvert keeps 10 ms of a phase and of an offset.
TEST(ScenarioLoader, PhaseTimesAndOnsetsAreWhole10Milliseconds) {
  EXPECT_THAT(ErrorAfterEdit("green_s: 26, amber_s: 3, red_s: 66",
                             "green_s: 26.004, amber_s: 3, red_s: 65.996"),
              HasSubstr("signals[0].green_s: 26.004 s is not a multiple of 10 ms"));
  EXPECT_THAT(ErrorAfterEdit("green_s: 26, amber_s: 3, red_s: 66",
                             "green_s: 26, amber_s: 0.001, red_s: 68.999"),
              HasSubstr("signals[0].amber_s: 0.001 s is not a multiple of 10 ms"));
  EXPECT_THAT(ErrorAfterEdit("red_s: 66, green_onset_s: 3}", "red_s: 66, green_onset_s: 3.004}"),
              HasSubstr("signals[0].green_onset_s: 3.004 s (with signal_time_base_s) is not a "
                        "multiple of 10 ms"));
  EXPECT_THAT(ErrorAfterEdit("signal_time_base_s: 0 ", "signal_time_base_s: 0.005 "),
              HasSubstr("green_onset_s"));
  std::string text = ReadFile(kPeachtree);
  text.replace(text.find("green_s: 26, amber_s: 3, red_s: 66"), 34,
               "green_s: 26.01, amber_s: 3, red_s: 65.99");
  const Scenario s = LoadScenario(WriteTemp("10ms.yaml", text));
  EXPECT_DOUBLE_EQ(s.signals[0].green_s, 26.01);
}

// Issue 24 item 17: a symbolic link loop is named as one, not "does not exist".
TEST(ScenarioLoader, ASymlinkLoopIsNamedAsOne) {
  const std::string dir = std::filesystem::path(WriteTemp("x", "")).parent_path().string();
  const std::string a = dir + "/loop_a.yaml", b = dir + "/loop_b.yaml";
  std::filesystem::remove(a);
  std::filesystem::remove(b);
  std::filesystem::create_symlink(b, a);
  std::filesystem::create_symlink(a, b);
  try {
    (void)LoadScenario(a);
    FAIL();
  } catch (const ConfigError& e) {
    EXPECT_THAT(std::string(e.what()),
                HasSubstr(a + ": cannot open the file: a symbolic link loop"));
  }
  try {
    (void)LoadScenario(dir + "/missing.yaml");
    FAIL();
  } catch (const ConfigError& e) {
    EXPECT_THAT(std::string(e.what()), HasSubstr("does not exist"));
  }
}

}  // namespace
}  // namespace ecovil::core
