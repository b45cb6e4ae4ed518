// Smoke test of the HDF5 wrapper (porelab/h5.h), as deal.II tests/quick_tests/hdf5.cc: each dataset
// type and attribute kind written and read back exactly, an extendible series appended to, and
// failing calls turned into porescale::Error with the object and the operation in the message,
// with nothing printed by HDF5 itself.
#include <gtest/gtest.h>
#include "scratch.h"
#include <unistd.h>

#include <filesystem>

#include "core/types.h"
#include "porelab/h5.h"

using namespace porescale;
namespace fs = std::filesystem;

namespace {

using porelab_test::scratch_file;




TEST(Hdf5Smoke, DatasetsAndAttributesRoundTrip) {
  const fs::path path = scratch_file("smoke.h5");
  const std::vector<double> d1{1.5, -2.25, 1e-300, 3.141592653589793};
  const std::vector<int64_t> i2{1, 2, 3, -4, 5, 9007199254740993};
  const std::vector<int32_t> i32{7, -8};
  const std::vector<uint8_t> u8{0, 1, 255};
  const std::vector<uint32_t> u32{0, 4294967295u};
  const std::vector<Vec3> v3{Vec3(1, 2, 3), Vec3(-4, 5e-9, 6)};
  {
    porelab::h5::File f = porelab::h5::File::create(path);
    f.set_attribute("scene", std::string("[contact]\nlaw = \"hertz_mindlin\"\n"));
    f.set_attribute("gravity_m_per_s2", -9.81);
    porelab::h5::Group g = f.create_group("data");
    g.write("doubles", d1).set_attribute("unit", std::string("m"));
    g.write("ints", i2, 2, 3);
    g.write("int32", i32);
    g.write("bytes", u8);
    g.write("uint32", u32);
    g.write("vectors", v3);
    g.write_strings("names", {"floor", "", "top wall"});
    g.set_attribute("count", int64_t{42});
    g.set_attribute("box", std::vector<double>{0.0, 1.0, 2.0});
    porelab::h5::Dataset s = g.create_series<double>("time_s", 4);
    for (int k = 0; k < 10; ++k) s.append(0.1 * k);
    f.flush();
  }
  const porelab::h5::File f = porelab::h5::File::open(path);
  EXPECT_EQ(f.string_attribute("scene"), "[contact]\nlaw = \"hertz_mindlin\"\n");
  EXPECT_EQ(f.double_attribute("gravity_m_per_s2"), -9.81);
  EXPECT_TRUE(f.exists("data/doubles"));
  EXPECT_FALSE(f.exists("data/missing"));
  EXPECT_FALSE(f.exists("nothing/here"));
  const porelab::h5::Group g = f.group("data");
  EXPECT_EQ(g.read<double>("doubles"), d1);
  EXPECT_EQ(g.dataset("doubles").string_attribute("unit"), "m");
  std::vector<hsize_t> dims;
  EXPECT_EQ(g.read<int64_t>("ints", &dims), i2);
  EXPECT_EQ(dims, (std::vector<hsize_t>{2, 3}));
  EXPECT_EQ(g.read<int32_t>("int32"), i32);
  EXPECT_EQ(g.read<uint8_t>("bytes"), u8);
  EXPECT_EQ(g.read<uint32_t>("uint32"), u32);
  EXPECT_EQ(g.read_vec3("vectors"), v3);
  EXPECT_EQ(g.read_strings("names"), (std::vector<std::string>{"floor", "", "top wall"}));
  EXPECT_EQ(g.int_attribute("count"), 42);
  EXPECT_EQ(g.doubles_attribute("box"), (std::vector<double>{0.0, 1.0, 2.0}));
  const std::vector<double> t = g.read<double>("time_s", &dims);
  ASSERT_EQ(dims, (std::vector<hsize_t>{10}));
  for (int k = 0; k < 10; ++k) EXPECT_EQ(t[k], 0.1 * k);
  EXPECT_EQ(g.children(), (std::vector<std::string>{"bytes", "doubles", "int32", "ints", "names", "time_s", "uint32", "vectors"}));
}

TEST(Hdf5Smoke, FailuresThrowErrorsWithContextAndPrintNothing) {
  const fs::path path = scratch_file("errors.h5");
  {
    porelab::h5::File f = porelab::h5::File::create(path);
    f.create_group("frames");
  }
  testing::internal::CaptureStderr();
  std::string missing_file, missing_dataset, duplicate_group;
  try {
    porelab::h5::File::open(scratch_file("does_not_exist.h5"));
  } catch (const Error& e) {
    missing_file = e.what();
  }
  const porelab::h5::File f = porelab::h5::File::open(path, porelab::h5::File::Mode::read);
  try {
    f.group("frames").dataset("position");
  } catch (const Error& e) {
    missing_dataset = e.what();
  }
  try {
    porelab::h5::File rw = porelab::h5::File::open(path, porelab::h5::File::Mode::read);
    rw.create_group("frames");  // read-only and already present
  } catch (const Error& e) {
    duplicate_group = e.what();
  }
  const std::string printed = testing::internal::GetCapturedStderr();
  EXPECT_NE(missing_file.find("cannot open file for reading"), std::string::npos) << missing_file;
  EXPECT_NE(missing_file.find("does_not_exist.h5"), std::string::npos) << missing_file;
  EXPECT_NE(missing_dataset.find("cannot open dataset"), std::string::npos) << missing_dataset;
  EXPECT_NE(missing_dataset.find("errors.h5:/frames/position"), std::string::npos) << missing_dataset;
  EXPECT_NE(duplicate_group.find("cannot create group"), std::string::npos) << duplicate_group;
  EXPECT_EQ(printed, "") << "HDF5 printed its own error stack";
  EXPECT_THROW(f.string_attribute("scene"), Error);
}

}  // namespace
