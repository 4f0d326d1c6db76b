// pcl_spinrec_recognize (issue 8): the --params file, the progress output, the staged output
// files, the result.json validator, and every bad-input path of the command line (exit 2, one
// line naming the file or option, nothing written to --out). No data needed: every input is
// generated here at run time.
#include <gtest/gtest.h>

#include <cstdio>
#include <random>
#include <sstream>

#include "app_runner.h"
#include "json_schema_lite.h"
#include "recognize/params_json.h"
#include "recognize/picture.h"
#include "recognize/progress.h"
#include "recognize/staged_files.h"

namespace pcl_spinrec {
namespace {

namespace fs = std::filesystem;
using Json = nlohmann::json;
using test::runRecognizeApp;
using test::writeFile;

Json loadSchema() { return Json::parse(test::readFile(PCL_SPINREC_RESULT_SCHEMA)); }

// ---------------------------------------------------------------- --params

/// Changes every leaf of a parameter document to another value of the same type.
void perturb(Json& j, int& counter) {
  for (auto it = j.begin(); it != j.end(); ++it) {
    ++counter;
    if (it->is_object()) {
      perturb(*it, counter);
    } else if (it->is_boolean()) {
      *it = !it->get<bool>();
    } else if (it->is_number_unsigned()) {
      *it = it->get<std::uint64_t>() + 1000 + static_cast<std::uint64_t>(counter);
    } else if (it->is_number_integer()) {
      *it = it->get<int>() + 1000 + counter;
    } else if (it->is_number()) {
      *it = it->get<double>() * 2.0 + 0.125 * counter;
    } else if (it->is_null()) {
      *it = {1.5, -2.0, 0.25 * counter};
    }
  }
}

TEST(ParamsJson, EveryKeyReadsIntoItsOwnField) {
  const Json defaults = app::paramsToJson(RecognizerParams{});
  Json changed = defaults;
  int counter = 0;
  perturb(changed, counter);
  RecognizerParams p;
  std::string why;
  ASSERT_TRUE(app::applyParamsJson(changed, p, &why)) << why;
  // Two keys sharing a field, or a key read into the wrong field, would not write back the same.
  EXPECT_EQ(app::paramsToJson(p), changed);
  EXPECT_NE(app::paramsToJson(p), defaults);
}

TEST(ParamsJson, AbsentKeysKeepTheirValues) {
  RecognizerParams p;
  p.execution.seed = 42;
  p.icp_max_iterations = 7;
  std::string why;
  ASSERT_TRUE(app::applyParamsJson(
      Json::parse(R"({"sampling_interval": 0.5, "recognition": {"grouping": {"gamma": 2}}})"), p,
      &why))
      << why;
  EXPECT_EQ(p.pipeline.sampling_interval, 0.5f);
  EXPECT_EQ(p.pipeline.recognition.grouping.gamma, 2.f);
  EXPECT_EQ(p.execution.seed, 42u);
  EXPECT_EQ(p.icp_max_iterations, 7);
  EXPECT_EQ(p.pipeline.image_width, RecognizerParams{}.pipeline.image_width);
}

TEST(ParamsJson, ViewpointNullOrThreeNumbers) {
  RecognizerParams p;
  std::string why;
  ASSERT_TRUE(app::applyParamsJson(
      Json::parse(R"({"recognition": {"verification": {"viewpoint": [1, 2, 3]}}})"), p, &why));
  EXPECT_TRUE(p.pipeline.recognition.verification.has_viewpoint);
  EXPECT_EQ(p.pipeline.recognition.verification.viewpoint, Eigen::Vector3f(1, 2, 3));
  ASSERT_TRUE(app::applyParamsJson(
      Json::parse(R"({"recognition": {"verification": {"viewpoint": null}}})"), p, &why));
  EXPECT_FALSE(p.pipeline.recognition.verification.has_viewpoint);
  EXPECT_FALSE(app::applyParamsJson(
      Json::parse(R"({"recognition": {"verification": {"viewpoint": [1, 2]}}})"), p, &why));
  EXPECT_NE(why.find("recognition.verification.viewpoint"), std::string::npos) << why;
}

TEST(ParamsJson, UnknownKeysAreNamedWithTheirPath) {
  const std::pair<const char*, const char*> cases[] = {
      {R"({"sampling_intervall": 1})", "'sampling_intervall'"},
      {R"({"recognition": {"grouping": {"gama": 1}}})", "'recognition.grouping.gama'"},
      {R"({"icp": {"enabled": true, "iterations": 3}})", "'icp.iterations'"},
      {R"({"normal_kk": 16})", "'normal_kk'"},
  };
  for (const auto& [doc, name] : cases) {
    RecognizerParams p;
    std::string why;
    EXPECT_FALSE(app::applyParamsJson(Json::parse(doc), p, &why)) << doc;
    EXPECT_NE(why.find("unknown key " + std::string(name)), std::string::npos) << why;
    EXPECT_EQ(why.find('\n'), std::string::npos) << why;
  }
}

// normal_k reaches loadSurface() (the app passes it on), so it is a key like the others.
TEST(ParamsJson, NormalKIsAKey) {
  RecognizerParams p;
  std::string why;
  ASSERT_TRUE(app::applyParamsJson(Json::parse(R"({"normal_k": 5})"), p, &why)) << why;
  EXPECT_EQ(p.normal_k, 5);
  ASSERT_TRUE(app::applyParamsJson(Json::parse(R"({"normal_k": 2})"), p, &why)) << why;
  EXPECT_FALSE(p.validate(&why));  // (what the app checks before any work)
  EXPECT_NE(why.find("normal_k"), std::string::npos) << why;
}

TEST(ParamsJson, WrongTypesAreNamed) {
  const std::pair<const char*, const char*> cases[] = {
      {R"({"image_width": "16"})", "'image_width' must be an integer"},
      {R"({"image_width": 16.5})", "'image_width' must be an integer"},
      {R"({"image_width": 9999999999})", "'image_width' must be an integer in the int range"},
      {R"({"seed": -1})", "'seed' must be an integer >= 0"},
      {R"({"sampling_interval": true})", "'sampling_interval' must be a number"},
      {R"({"sampling_interval": 1e300})", "'sampling_interval' must be a finite number"},
      {R"({"icp": {"enabled": 1}})", "'icp.enabled' must be true or false"},
      {R"({"recognition": 3})", "'recognition' must be an object"},
      {R"([1, 2])", "must be a JSON object"},
  };
  for (const auto& [doc, message] : cases) {
    RecognizerParams p;
    std::string why;
    EXPECT_FALSE(app::applyParamsJson(Json::parse(doc), p, &why)) << doc;
    EXPECT_NE(why.find(message), std::string::npos) << doc << " -> " << why;
  }
}

TEST(ParamsJson, KeyListMatchesTheDocument) {
  const Json doc = app::paramsToJson(RecognizerParams{});
  std::size_t leaves = 0;
  for (const auto& key : app::paramKeys()) {
    std::string pointer = "/" + key;
    for (char& c : pointer)
      if (c == '.') c = '/';
    EXPECT_TRUE(doc.contains(Json::json_pointer(pointer))) << key;
    ++leaves;
  }
  EXPECT_EQ(doc.flatten().size(), leaves);
}

TEST(ParamsJson, SchemaDescribesExactlyTheParameters) {
  const Json schema = loadSchema();
  const Json& parameters = schema["properties"]["parameters"];
  RecognizerParams p;
  EXPECT_TRUE(test::validateJson(app::paramsToJson(p), parameters).empty());
  p.pipeline.recognition.verification.has_viewpoint = true;
  EXPECT_TRUE(test::validateJson(app::paramsToJson(p), parameters).empty());
  Json extra = app::paramsToJson(p);
  extra["recognition"]["grouping"]["surprise"] = 1;
  EXPECT_FALSE(test::validateJson(extra, parameters).empty());
  Json missing = app::paramsToJson(p);
  missing["icp"].erase("max_distance");
  EXPECT_FALSE(test::validateJson(missing, parameters).empty());
}

// ---------------------------------------------------------------- the validator itself

TEST(JsonSchemaLite, AcceptsAValidDocumentAndReportsEachViolation) {
  const Json schema = Json::parse(R"({
    "type": "object", "required": ["a", "m"], "additionalProperties": false,
    "properties": {
      "a": {"type": "integer"},
      "s": {"type": ["string", "null"]},
      "m": {"type": "array", "minItems": 2, "maxItems": 2,
            "items": {"type": "array", "items": {"type": "number"}}}}})");
  EXPECT_TRUE(
      test::validateJson(Json::parse(R"({"a": 1, "m": [[1.5], []], "s": null})"), schema).empty());
  const std::pair<const char*, const char*> cases[] = {
      {R"({"m": [[], []]})", "/: missing required key 'a'"},
      {R"({"a": 1.5, "m": [[], []]})", "/a: expected type \"integer\""},
      {R"({"a": 1, "m": [[]]})", "/m: fewer than 2"},
      {R"({"a": 1, "m": [[], [], []]})", "/m: more than 2"},
      {R"({"a": 1, "m": [[], ["x"]]})", "/m/1/0: expected type \"number\""},
      {R"({"a": 1, "m": [[], []], "z": 0})", "/z: key not in the schema"},
      {R"({"a": 1, "m": [[], []], "s": 3})", "/s: expected type [\"string\",\"null\"]"},
      {R"([])", "/: expected type \"object\""},
  };
  for (const auto& [doc, message] : cases) {
    const auto errors = test::validateJson(Json::parse(doc), schema);
    ASSERT_EQ(errors.size(), 1u) << doc;
    EXPECT_NE(errors[0].find(message), std::string::npos) << doc << " -> " << errors[0];
  }
}

TEST(JsonSchemaLite, ReportsKeywordsItDoesNotImplement) {
  const auto errors =
      test::validateJson(Json(3), Json::parse(R"({"type": "integer", "minimum": 5})"));
  ASSERT_EQ(errors.size(), 1u);
  EXPECT_NE(errors[0].find("unsupported keyword 'minimum'"), std::string::npos);
}

// ---------------------------------------------------------------- progress, files, sizes

std::string progressOutput(bool terminal, bool quiet) {
  std::FILE* f = std::tmpfile();
  {
    app::Progress progress(f, terminal, quiet);
    progress.update("resampling", 0.0);
    progress.update("resampling", 0.5);
    progress.update("resampling", 0.5);
    progress.update("matching", 0.2);
    progress.line("a message");
    progress.update("icp", 0.0);
  }  // the destructor ends the last stage
  std::rewind(f);
  std::string text;
  for (int c; (c = std::fgetc(f)) != EOF;) text.push_back(static_cast<char>(c));
  std::fclose(f);
  return text;
}

TEST(Progress, PlainLinesWhenNotATerminal) {
  const std::string text = progressOutput(false, false);
  EXPECT_EQ(text.find('\r'), std::string::npos) << text;
  std::istringstream in(text);
  std::vector<std::string> lines;
  for (std::string l; std::getline(in, l);) lines.push_back(l.substr(0, l.find(" in ")));
  const std::vector<std::string> expected = {"resampling ...", "resampling: done", "matching ...",
                                             "matching: done", "a message",        "icp ...",
                                             "icp: done"};
  EXPECT_EQ(lines, expected) << text;
}

TEST(Progress, OneRedrawnBarPerStageOnATerminal) {
  const std::string text = progressOutput(true, false);
  std::istringstream in(text);
  std::vector<std::string> lines;
  for (std::string l; std::getline(in, l);) lines.push_back(l);
  ASSERT_EQ(lines.size(), 4u) << text;  // resampling, matching, the message, icp
  EXPECT_EQ(lines[0].find("\rresampling"), 0u);
  EXPECT_NE(lines[0].find(" 50%"), std::string::npos);
  EXPECT_EQ(lines[0].find(" 50%"), lines[0].rfind(" 50%")) << "redrawn without a change";
  EXPECT_EQ(lines[2], "a message");
  EXPECT_NE(lines[3].find("##############################] "), std::string::npos);
}

TEST(Progress, QuietPrintsNothing) { EXPECT_EQ(progressOutput(true, true), ""); }

TEST(StagedFiles, NothingAppearsUntilEverythingIsWritten) {
  const fs::path dir = test::freshTempDir("staged") / "out";
  std::string why;
  {
    app::StagedFiles files(dir);
    ASSERT_TRUE(files.prepare(&why)) << why;
    ASSERT_TRUE(files.add("a.ply", "aaa", &why)) << why;
    EXPECT_FALSE(files.addWith(
        "b.png", [](const std::string&) { return false; }, &why));
    EXPECT_NE(why.find("b.part-"), std::string::npos) << why;
    EXPECT_FALSE(fs::exists(dir / "a.ply"));
  }  // failed: the destructor removes the temporaries
  EXPECT_TRUE(test::listFolder(dir).empty());
  {
    app::StagedFiles files(dir);
    ASSERT_TRUE(files.prepare(&why));
    ASSERT_TRUE(files.add("a.ply", "aaa", &why));
    ASSERT_TRUE(files.add("result.json", "{}", &why));
    EXPECT_EQ(test::listFolder(dir).size(), 2u);
    EXPECT_FALSE(fs::exists(dir / "result.json"));
    ASSERT_TRUE(files.commit(&why)) << why;
  }
  EXPECT_EQ(test::readFile(dir / "a.ply"), "aaa");
  EXPECT_EQ(test::readFile(dir / "result.json"), "{}");
  EXPECT_EQ(test::listFolder(dir).size(), 2u);
}

TEST(StagedFiles, NamesInASubfolderAreStagedAndRenamedThere) {
  const fs::path dir = test::freshTempDir("staged_sub") / "out";
  std::string why;
  app::StagedFiles files(dir);
  ASSERT_TRUE(files.prepare(&why)) << why;
  ASSERT_TRUE(files.add("instances/a_1.ply", "one", &why)) << why;
  EXPECT_FALSE(fs::exists(dir / "instances" / "a_1.ply"));  // staged beside it, not yet there
  ASSERT_TRUE(files.commit(&why)) << why;
  EXPECT_EQ(test::readFile(dir / "instances" / "a_1.ply"), "one");
  EXPECT_EQ(test::listFolder(dir / "instances").size(), 1u);
}

/// Fraction of the picture's pixels that are not the white background.
double coveredFraction(const std::vector<unsigned char>& rgb) {
  std::size_t covered = 0;
  for (std::size_t k = 0; k + 2 < rgb.size(); k += 3)
    covered += !(rgb[k] == 255 && rgb[k + 1] == 255 && rgb[k + 2] == 255);
  return static_cast<double>(covered) / static_cast<double>(rgb.size() / 3);
}

TEST(Picture, AFloorScanIsSeenFromAboveNotAsAThinBand) {
  // A 12 x 8 m floor (samples every 5 cm, normals up) scanned from a tripod 1.5 m above, 3 m
  // beyond one end: seen from there it is a band far wider than high.
  OrientedPoints floor;
  for (int i = 0; i < 240; ++i)
    for (int j = 0; j < 160; ++j) {
      floor.points.emplace_back(0.05f * i, 0.05f * j - 4.f, 0.f);
      floor.normals.emplace_back(0.f, 0.f, 1.f);
    }
  const Eigen::Vector3f tripod(-3.f, 0.f, 1.5f);
  Eigen::Vector3f center = Eigen::Vector3f::Zero();
  for (const auto& p : floor.points) center += p;
  center /= static_cast<float>(floor.size());
  const app::PictureView view = app::pictureView(floor.points, center, tripod);
  EXPECT_TRUE(view.from_above);
  EXPECT_EQ(view.forward, -Eigen::Vector3f::UnitZ());
  const std::vector<unsigned char> picture = app::renderModels(floor, 0.05f, {}, tripod, 320, 240);
  EXPECT_GT(coveredFraction(picture), 0.5);  // the floor fills the picture (12 x 8 m in 4:3)
  // A room of the same floor with walls 3 m high is not flat: seen from the scanner.
  OrientedPoints room = floor;
  for (int i = 0; i < 240; ++i)
    for (int k = 0; k < 60; ++k) {
      room.points.emplace_back(0.05f * i, 4.f, 0.05f * k);
      room.normals.emplace_back(0.f, -1.f, 0.f);
    }
  EXPECT_FALSE(app::pictureView(room.points, center, tripod).from_above);
  // A scanner looking down steeply at the floor (from 10 m up) keeps its own view.
  EXPECT_FALSE(app::pictureView(floor.points, center, Eigen::Vector3f(6.f, 0.f, 10.f)).from_above);
}

TEST(ImageSize, ParsesWidthByHeight) {
  int w = 0, h = 0;
  std::string why;
  EXPECT_TRUE(app::parseImageSize("320x200", w, h, &why));
  EXPECT_EQ(w, 320);
  EXPECT_EQ(h, 200);
  EXPECT_TRUE(app::parseImageSize("16X8192", w, h, &why));
  for (const char* bad : {"", "320", "320x", "x200", "0x200", "320x-2", "15x100", "9000x10",
                          "32 0x200", "320x200x3", "1e3x100"})
    EXPECT_FALSE(app::parseImageSize(bad, w, h, &why)) << bad;
}

// ---------------------------------------------------------------- the command line

/// A closed 0.1 m cube as an ASCII PLY mesh: a valid model (and scene) for the error paths.
std::string cubePly() {
  std::ostringstream s;
  s << "ply\nformat ascii 1.0\nelement vertex 8\nproperty float x\nproperty float y\n"
       "property float z\nelement face 12\nproperty list uchar int vertex_indices\nend_header\n";
  for (int i = 0; i < 8; ++i)
    s << 0.1 * (i & 1) << ' ' << 0.1 * (i >> 1 & 1) << ' ' << 0.1 * (i >> 2) << '\n';
  const int faces[12][3] = {{0, 2, 1}, {1, 2, 3}, {4, 5, 6}, {5, 7, 6}, {0, 1, 4}, {1, 5, 4},
                            {2, 6, 3}, {3, 6, 7}, {0, 4, 2}, {2, 4, 6}, {1, 3, 5}, {3, 7, 5}};
  for (const auto& f : faces) s << "3 " << f[0] << ' ' << f[1] << ' ' << f[2] << '\n';
  return s.str();
}

class RecognizeCli : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = test::freshTempDir(::testing::UnitTest::GetInstance()->current_test_info()->name());
    cube_ = (dir_ / "cube.ply").string();
    writeFile(cube_, cubePly());
    out_ = (dir_ / "out").string();
  }
  void TearDown() override {
    std::error_code ec;
    if (!HasFailure()) fs::remove_all(dir_, ec);
  }
  std::string file(const std::string& name, const std::string& content) const {
    writeFile(dir_ / name, content);
    return (dir_ / name).string();
  }
  /// Runs the app (with --out) and expects exit 2, one stderr line containing every `needle`,
  /// and nothing in the --out folder.
  void expectRejected(std::vector<std::string> args, const std::vector<std::string>& needles) {
    args.push_back("--out");
    args.push_back(out_);
    const test::AppRun run = runRecognizeApp(args, dir_);
    EXPECT_EQ(run.exit_code, 2) << run.err;
    const auto lines = run.errLines();
    EXPECT_EQ(lines.size(), 1u) << run.err;
    for (const auto& needle : needles)
      EXPECT_NE(run.err.find(needle), std::string::npos) << "'" << needle << "' in: " << run.err;
    EXPECT_TRUE(test::listFolder(out_).empty()) << out_ << " is not empty";
  }
  fs::path dir_;
  std::string cube_, out_;
};

TEST_F(RecognizeCli, HelpListsEveryOption) {
  const test::AppRun run = runRecognizeApp({"--help"}, dir_);
  EXPECT_EQ(run.exit_code, 0);
  for (const char* option :
       {"--model", "--scene", "--demo", "--params", "--print-params", "--interval", "--out",
        "--image-size", "--threads", "--seed", "--gt", "--max-instances", "--max-memory", "--quiet",
        "--verbose", "Exit codes"})
    EXPECT_NE(run.out.find(option), std::string::npos) << option;
}

TEST_F(RecognizeCli, TruncatedPly) {
  const std::string scene = file("truncated.ply",
                                 "ply\nformat ascii 1.0\nelement vertex 50\nproperty float x\n"
                                 "property float y\nproperty float z\nelement face 20\n"
                                 "property list uchar int vertex_indices\nend_header\n"
                                 "0 0 0\n1 0 0\n0 1 0\n");
  expectRejected({"--model", cube_, "--scene", scene}, {"--scene", "truncated.ply"});
}

TEST_F(RecognizeCli, BinaryGarbageNamedPcd) {
  std::mt19937 rng(7);
  std::string bytes(4096, '\0');
  for (char& c : bytes) c = static_cast<char>(rng() & 0xff);
  const std::string scene = file("garbage.pcd", bytes);
  expectRejected({"--model", cube_, "--scene", scene}, {"--scene", "garbage.pcd"});
}

TEST_F(RecognizeCli, EmptyScene) {
  const std::string scene = file("empty.pcd",
                                 "# .PCD v0.7\nVERSION 0.7\nFIELDS x y z\nSIZE 4 4 4\nTYPE F F F\n"
                                 "COUNT 1 1 1\nWIDTH 0\nHEIGHT 1\nVIEWPOINT 0 0 0 1 0 0 0\n"
                                 "POINTS 0\nDATA ascii\n");
  expectRejected({"--model", cube_, "--scene", scene}, {"--scene", "empty.pcd"});
}

TEST_F(RecognizeCli, ModelWithNoFacesAndNoPoints) {
  const std::string model = file("nothing.ply",
                                 "ply\nformat ascii 1.0\nelement vertex 0\nproperty float x\n"
                                 "property float y\nproperty float z\nelement face 0\n"
                                 "property list uchar int vertex_indices\nend_header\n");
  expectRejected({"--model", model, "--scene", cube_}, {"--model", "nothing.ply"});
  const std::string obj = file("nothing.obj", "# no vertices, no faces\n");
  expectRejected({"--model", obj, "--scene", cube_}, {"--model", "nothing.obj"});
}

TEST_F(RecognizeCli, MissingFile) {
  const std::string missing = (dir_ / "no_such_scene.ply").string();
  expectRejected({"--model", cube_, "--scene", missing}, {"--scene", "no_such_scene.ply"});
}

TEST_F(RecognizeCli, ConflictingOrMissingOptions) {
  expectRejected({"--demo", "--model", cube_}, {"--demo", "--model"});
  expectRejected({"--demo", "--gt", cube_}, {"--demo", "--gt"});
  expectRejected({"--model", cube_, "--scene", cube_, "--quiet", "--verbose"},
                 {"--quiet", "--verbose"});
  expectRejected({"--model", cube_}, {"--scene"});
  expectRejected({"--model", cube_, "--scene", cube_, "--threads", "-1"}, {"--threads"});
  expectRejected({"--model", cube_, "--scene", cube_, "--seed", "-1"}, {"--seed", "'-1'"});
  expectRejected({"--model", cube_, "--scene", cube_, "--interval", "abc"}, {"interval"});
  expectRejected({"--model", cube_, "--scene", cube_, "--frobnicate"}, {"frobnicate"});
  expectRejected({"--model", cube_, "--scene", cube_, "--image-size", "640by480"},
                 {"--image-size", "640by480"});
}

TEST_F(RecognizeCli, OutIsAFile) {
  const std::string not_a_folder = file("out_file", "x");
  const test::AppRun run =
      runRecognizeApp({"--model", cube_, "--scene", cube_, "--out", not_a_folder}, dir_);
  EXPECT_EQ(run.exit_code, 2);
  ASSERT_EQ(run.errLines().size(), 1u) << run.err;
  EXPECT_NE(run.err.find("--out"), std::string::npos) << run.err;
  EXPECT_EQ(test::readFile(not_a_folder), "x");
}

TEST_F(RecognizeCli, BadParamsFiles) {
  const std::string unknown = file("unknown.json", R"({"recognition": {"groupin": {}}})");
  expectRejected({"--model", cube_, "--scene", cube_, "--params", unknown},
                 {"--params", "unknown.json", "'recognition.groupin'"});
  const std::string wrong = file("wrong.json", R"({"coarse_level": "2"})");
  expectRejected({"--model", cube_, "--scene", cube_, "--params", wrong},
                 {"--params", "wrong.json", "'coarse_level'", "integer"});
  const std::string broken = file("broken.json", R"({"coarse_level": 2,)");
  expectRejected({"--model", cube_, "--scene", cube_, "--params", broken},
                 {"--params", "broken.json", "not valid JSON"});
  const std::string invalid = file("invalid.json", R"({"image_width": 15})");
  expectRejected({"--model", cube_, "--scene", cube_, "--params", invalid},
                 {"invalid.json", "image_width"});
  expectRejected({"--model", cube_, "--scene", cube_, "--params", (dir_ / "none.json").string()},
                 {"--params", "none.json"});
}

TEST_F(RecognizeCli, FlagsOverrideTheParamsFile) {
  const std::string params = file(
      "p.json",
      R"({"seed": 4, "sampling_interval": 0.25, "threads": 3, "recognition": {"max_instances": 2,
          "grouping": {"gamma": 0.5}}})");
  test::AppRun run = runRecognizeApp(
      {"--print-params", "--params", params, "--seed", "9", "--interval", "0.125"}, dir_);
  ASSERT_EQ(run.exit_code, 0) << run.err;
  const Json printed = Json::parse(run.out);
  EXPECT_EQ(printed["seed"], 9);                   // flag
  EXPECT_EQ(printed["sampling_interval"], 0.125);  // flag
  EXPECT_EQ(printed["threads"], 3);                // file (flag left at its default)
  EXPECT_EQ(printed["recognition"]["max_instances"], 2);
  EXPECT_EQ(printed["recognition"]["grouping"]["gamma"], 0.5);
  // What --print-params prints is itself a params file giving the same parameters.
  const std::string again = file("again.json", run.out);
  run = runRecognizeApp({"--print-params", "--params", again}, dir_);
  ASSERT_EQ(run.exit_code, 0) << run.err;
  EXPECT_EQ(Json::parse(run.out), printed);
}

}  // namespace
}  // namespace pcl_spinrec
