#include "cas/cas_json.h"
#include "common/error.h"
#include "support/nets.h"

#include <gtest/gtest.h>

#include <cstdio>
#include <fstream>

using namespace dupin;

namespace {
std::string tempPath(const std::string& name) {
  return testing::TempDir() + "/" + name;
}

CyclidicCas sampleCas() {
  CircularNetSpec spec;
  spec.kind = CircularNetKind::Cyclide;
  spec.m = 3;
  spec.n = 4;
  return buildCyclidicCas(generateCircularNet(spec), CasOptions{});
}

void expectRefused(const nlohmann::json& doc, const std::string& keyword) {
  try {
    casFromJson(doc, "broken.json");
    FAIL() << "expected InputError mentioning " << keyword;
  } catch (const InputError& e) {
    EXPECT_EQ(e.file(), "broken.json");
    EXPECT_NE(std::string(e.what()).find(keyword), std::string::npos) << e.what();
  }
}
} // namespace

TEST(CasJson, RoundTripIsExact) {
  const CyclidicCas cas = sampleCas();
  const std::string path = tempPath("roundtrip_cas.json");
  writeCasJson(path, cas, "sample");
  const CyclidicCas back = readCasJson(path);
  ASSERT_EQ(back.mesh.vertices.size(), cas.mesh.vertices.size());
  EXPECT_EQ(back.mesh.faces, cas.mesh.faces);
  for (size_t v = 0; v < cas.mesh.vertices.size(); ++v) {
    EXPECT_EQ(back.mesh.vertices[v], cas.mesh.vertices[v]);
    EXPECT_EQ(back.frames[v], cas.frames[v]);
  }
  EXPECT_EQ(back.labels, cas.labels);
  for (size_t f = 0; f < cas.patches.size(); ++f)
    for (int i = 0; i < 3; ++i)
      for (int j = 0; j < 3; ++j) {
        EXPECT_EQ(back.patches[f].controlPoint(i, j), cas.patches[f].controlPoint(i, j));
        EXPECT_EQ(back.patches[f].weight(i, j), cas.patches[f].weight(i, j));
      }
  // writing the read-back structure gives the same document
  EXPECT_EQ(casToJson(back, "sample"), casToJson(cas, "sample"));
  std::remove(path.c_str());
}

TEST(CasJson, DocumentHasTheDocumentedKeysAndConventions) {
  const CyclidicCas cas = sampleCas();
  const nlohmann::json doc = casToJson(cas);
  for (const char* key : {"vertices", "faces", "frames", "edges", "patches", "metrics"})
    EXPECT_TRUE(doc.contains(key)) << key;
  const auto& patch = doc["patches"][0];
  const auto& face = doc["faces"][0];
  const auto& cp = patch["control_points"];
  // corner [0][0] at the face's first vertex, [2][0] at its second
  for (int c = 0; c < 3; ++c) {
    EXPECT_EQ(cp[0][0][c].get<double>(), doc["vertices"][face[0].get<int>()][c].get<double>());
    EXPECT_NEAR(cp[2][0][c].get<double>(), doc["vertices"][face[1].get<int>()][c].get<double>(), 1e-12);
  }
  EXPECT_DOUBLE_EQ(patch["weights"][0][0].get<double>(), 1.0);
}

TEST(CasJson, RefusesBrokenDocuments) {
  const nlohmann::json good = casToJson(sampleCas());
  expectRefused(nlohmann::json::array(), "not a dupin cas.json");
  nlohmann::json d = good;
  d.erase("frames");
  expectRefused(d, "frames");
  d = good;
  d["vertices"][2] = "oops";
  expectRefused(d, "vertices[2]");
  d = good;
  d["faces"][1][2] = 100000;
  expectRefused(d, "out of range");
  d = good;
  d["frames"][0][0] = {2.0, 0.0, 0.0};
  expectRefused(d, "orthonormal");
  d = good;
  d["edges"][0]["a_vw"] = {0.6, 0.8, 0.0};
  expectRefused(d, "edges[0].a_vw");
  d = good;
  d["version"] = 99;
  expectRefused(d, "version");
  // unreadable and invalid files name the file
  EXPECT_THROW(readCasJson(tempPath("does_not_exist.json")), InputError);
  const std::string garbage = tempPath("garbage.json");
  std::ofstream(garbage) << "{ not json";
  try {
    readCasJson(garbage);
    FAIL();
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("garbage.json"), std::string::npos);
  }
  std::remove(garbage.c_str());
}
