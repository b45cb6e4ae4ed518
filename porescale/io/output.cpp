#include "io/output.h"

#include <fmt/format.h>

#include <cerrno>
#include <cmath>
#include <cstring>
#include <ctime>
#include <set>

#include "engine/simulation.h"
#include "porelab/output_dir.h"
#include "wall/wall.h"

#ifndef PORELAB_VERSION
#define PORELAB_VERSION "unknown"
#endif

namespace porescale {
namespace {

porelab::h5::File create_run_file(const std::filesystem::path& dir) {
  std::error_code ec;
  std::filesystem::create_directories(dir, ec);
  if (ec) throw Error(fmt::format("output: cannot create directory '{}': {}", dir.string(), ec.message()));
  return porelab::h5::File::create(dir / "run.h5");
}

std::string utc_now() {
  const std::time_t now = std::time(nullptr);
  std::tm tm{};
  gmtime_r(&now, &tm);
  char buf[32];
  std::strftime(buf, sizeof buf, "%Y-%m-%dT%H:%M:%SZ", &tm);
  return buf;
}

void set_unit(porelab::h5::Dataset d, const char* unit) { d.set_attribute("unit", std::string(unit)); }

}  // namespace

std::string RunWriter::frame_name(int frame) { return fmt::format("{:06d}", frame); }

RunWriter::RunWriter(std::filesystem::path dir, const std::string& scene_text)
    : dir_(std::move(dir)), file_(create_run_file(dir_)) {
  file_.set_attribute("scene", scene_text);
  file_.set_attribute("porelab_version", std::string(PORELAB_VERSION));
  file_.set_attribute("created", utc_now());
  file_.create_group("series");
  file_.create_group("frames");
  // series.csv is truncated now (an earlier run's rows must not survive); set_series_columns writes it
  if (!std::ofstream(dir_ / "series.csv", std::ios::out | std::ios::trunc))
    throw Error(fmt::format("output: cannot create '{}'", (dir_ / "series.csv").string()));
  file_.flush();
}

RunWriter::~RunWriter() {
  try {
    flush();
  } catch (...) {  // a destructor must not throw; the last successful flush already left valid files
  }
}

void RunWriter::set_series_columns(std::vector<std::string> names) {
  if (series_) {
    if (names == series_->columns()) return;
    throw Error(fmt::format("output: series columns are already set ({}); they cannot change during a run",
                            fmt::join(series_->columns(), ", ")));
  }
  series_ = std::make_unique<porelab::SeriesWriter>(dir_ / "series.csv", std::move(names), file_.group("series"));
  file_.flush();
}

void RunWriter::append_series(const std::vector<double>& row) {
  if (!series_) throw Error("output: append_series before set_series_columns");
  series_->row(row);
  file_.flush();
}

porelab::h5::Group RunWriter::write_frame(const Simulation& sim) {
  const ParticleStore& P = sim.particles();
  const size_t n = P.size();
  const int number = frames();
  porelab::h5::Group frames = file_.group("frames");
  if (frames.exists(frame_name(number))) frames.remove(frame_name(number));  // left by a write that failed
  porelab::h5::Group g = frames.create_group(frame_name(number));
  g.set_attribute("time_s", sim.time());
  g.set_attribute("step", static_cast<int64_t>(sim.steps()));

  set_unit(g.write("position", P.position), "m");
  set_unit(g.write("velocity", P.velocity), "m/s");
  set_unit(g.write("angular_velocity", P.angular_velocity), "rad/s");
  set_unit(g.write("orientation", P.orientation), "1");
  set_unit(g.write("radius", P.radius), "m");
  set_unit(g.write("id", P.id), "1");
  set_unit(g.write("material", P.material), "1");

  const auto& walls = sim.walls();
  if (!walls.empty()) {
    porelab::h5::Group wg = g.create_group("walls");
    std::vector<std::string> names, kinds;
    std::vector<Vec3> point, force;
    std::vector<double> radius, normal_force, stress, displacement, normal_velocity;
    std::vector<int32_t> contacts;
    for (const auto& w : walls) {
      names.push_back(w->name);
      kinds.push_back(w->kind());
      if (const auto* plane = dynamic_cast<const PlaneWall*>(w.get())) {
        point.push_back(plane->point());
        radius.push_back(NAN);
      } else if (const auto* cyl = dynamic_cast<const CylinderWall*>(w.get())) {
        point.push_back(cyl->point());
        radius.push_back(cyl->radius());
      } else {
        point.push_back(Vec3::Constant(NAN));
        radius.push_back(NAN);
      }
      force.push_back(w->force);
      normal_force.push_back(w->normal_force);
      stress.push_back(w->stress);
      displacement.push_back(w->displacement);
      normal_velocity.push_back(w->normal_velocity);
      contacts.push_back(w->contacts);
    }
    wg.write_strings("name", names);
    wg.write_strings("kind", kinds);
    set_unit(wg.write("point", point), "m");
    set_unit(wg.write("radius", radius), "m");
    set_unit(wg.write("force", force), "N");
    set_unit(wg.write("normal_force", normal_force), "N");
    set_unit(wg.write("stress", stress), "Pa");
    set_unit(wg.write("displacement", displacement), "m");
    set_unit(wg.write("normal_velocity", normal_velocity), "m/s");
    set_unit(wg.write("contacts", contacts), "1");
  }
  if (!materials_written_) {
    std::vector<std::string> names;
    for (const auto& m : sim.materials().all()) names.push_back(m.name);
    file_.write_strings("materials", names);
    materials_written_ = true;
  }
  file_.flush();
  frames_.push_back({number, sim.time(), sim.steps(), n});
  write_xdmf();
  return g;
}

void RunWriter::flush() {
  if (series_) series_->flush();
  file_.flush();
}

void RunWriter::write_xdmf() const {
  // Paths inside the XDMF are relative to its own directory, where run.h5 lies.
  std::string x;
  x += "<?xml version=\"1.0\" ?>\n";
  x += "<Xdmf Version=\"3.0\" xmlns:xi=\"http://www.w3.org/2001/XInclude\">\n";
  x += "  <Domain>\n";
  x += "    <Grid Name=\"particles\" GridType=\"Collection\" CollectionType=\"Temporal\">\n";
  auto item = [](const std::string& frame, const char* name, const std::string& dims, const char* number, int precision) {
    return fmt::format("<DataItem Dimensions=\"{}\" NumberType=\"{}\" Precision=\"{}\" Format=\"HDF\">run.h5:/frames/{}/{}</DataItem>", dims,
                       number, precision, frame, name);
  };
  for (const FrameInfo& f : frames_) {
    const std::string fr = frame_name(f.number);
    const std::string n = std::to_string(f.particles);
    x += fmt::format("      <Grid Name=\"frame_{}\" GridType=\"Uniform\">\n", fr);
    x += fmt::format("        <Time Value=\"{:.17g}\"/>\n", f.time);
    x += fmt::format("        <Information Name=\"step\" Value=\"{}\"/>\n", f.step);
    x += fmt::format("        <Topology TopologyType=\"Polyvertex\" NumberOfElements=\"{}\" NodesPerElement=\"1\"/>\n", n);
    x += fmt::format("        <Geometry GeometryType=\"XYZ\">\n          {}\n        </Geometry>\n",
                     item(fr, "position", n + " 3", "Float", 8));
    auto attribute = [&](const char* name, const char* type, const std::string& dims, const char* number, int precision) {
      x += fmt::format("        <Attribute Name=\"{}\" AttributeType=\"{}\" Center=\"Node\">\n          {}\n        </Attribute>\n", name,
                       type, item(fr, name, dims, number, precision));
    };
    attribute("radius", "Scalar", n, "Float", 8);
    attribute("velocity", "Vector", n + " 3", "Float", 8);
    attribute("angular_velocity", "Vector", n + " 3", "Float", 8);
    attribute("id", "Scalar", n, "Int", 8);
    attribute("material", "Scalar", n, "Int", 4);
    x += "      </Grid>\n";
  }
  x += "    </Grid>\n  </Domain>\n</Xdmf>\n";

  porelab::write_file_atomic(dir_ / "run.xdmf", x);  // a reader sees the old or the new file
}

}  // namespace porescale
