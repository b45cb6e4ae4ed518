#include "io/output.h"

#include <fmt/format.h>

#include <cerrno>
#include <cmath>
#include <cstring>
#include <ctime>
#include <numeric>
#include <string_view>
#include <set>

#include "bond/bond_io.h"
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

void set_unit(porelab::h5::Dataset d, const char* unit) { d.set_attribute("unit", std::string(unit)); }

}  // namespace

std::string RunWriter::frame_name(int frame) { return fmt::format("{:06d}", frame); }

RunWriter::RunWriter(std::filesystem::path dir, const std::string& scene_text)
    : dir_(std::move(dir)), file_(create_run_file(dir_)) {
  file_.set_attribute("scene", scene_text);
  file_.set_attribute("porelab_version", std::string(PORELAB_VERSION));
  file_.set_attribute("created", porelab::utc_now());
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

void RunWriter::append_series(const std::vector<double>& row, bool flush) {
  if (!series_) throw Error("output: append_series before set_series_columns");
  series_->row(row, flush);
  if (flush) file_.flush();
}

void RunWriter::write_frame(const Simulation& sim) {
  const ParticleStore& P = sim.particles();
  const size_t n = P.size();
  const int number = frames();
  porelab::h5::Group frames = file_.group("frames");
  if (frames.exists(frame_name(number))) frames.remove(frame_name(number));  // left by a write that failed
  porelab::h5::Group g = frames.create_group(frame_name(number));
  g.set_attribute("time_s", sim.time());
  g.set_attribute("step", static_cast<int64_t>(sim.steps()));
  FrameInfo info{number, sim.time(), sim.steps(), n};

  set_unit(g.write("position", P.position), "m");
  set_unit(g.write("velocity", P.velocity), "m/s");
  set_unit(g.write("angular_velocity", P.angular_velocity), "rad/s");
  set_unit(g.write("orientation", P.orientation), "1");
  set_unit(g.write("radius", P.radius), "m");
  set_unit(g.write("id", P.id), "1");
  set_unit(g.write("material", P.material), "1");
  // displacement since the run's first frame, by particle id (0 for particles that came later)
  if (first_position_.empty())
    for (size_t k = 0; k < n; ++k) first_position_.emplace(P.id[k], P.position[k]);
  std::vector<Vec3> displacement(n, Vec3::Zero());
  for (size_t k = 0; k < n; ++k)
    if (const auto it = first_position_.find(P.id[k]); it != first_position_.end()) displacement[k] = P.position[k] - it->second;
  set_unit(g.write("displacement", displacement), "m");
  std::vector<int64_t> vertex(n);
  std::iota(vertex.begin(), vertex.end(), int64_t{0});
  set_unit(g.write("vertex", vertex), "1");

  const auto& walls = sim.walls();
  if (!walls.empty()) info.wall_triangles = write_walls(g, sim, info.wall_nodes);
  if (const BondModel* b = sim.bond_model()) {
    write_bond_frame(g, *b, P);
    info.bonds = b->size();
    info.cracks = b->breaks().size();
    write_bond_breaks(g, "cracks", b->breaks());
    std::vector<int64_t> crack_vertex(info.cracks);
    std::iota(crack_vertex.begin(), crack_vertex.end(), int64_t{0});
    set_unit(g.group("cracks").write("vertex", crack_vertex), "1");
  }
  if (!materials_written_) {
    std::vector<std::string> names;
    for (const auto& m : sim.materials().all()) names.push_back(m.name);
    file_.write_strings("materials", names);
    materials_written_ = true;
  }
  file_.flush();
  frames_.push_back(info);
  write_xdmf();
}

size_t RunWriter::write_walls(porelab::h5::Group& frame, const Simulation& sim, size_t& surface_nodes) {
  const auto& walls = sim.walls();
  porelab::h5::Group wg = frame.create_group("walls");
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

  // the surfaces, infinite walls drawn over the particles' extent with a margin of 10% (at least
  // two largest radii) on every side
  const ParticleStore& P = sim.particles();
  Vec3 lo = Vec3::Zero(), hi = Vec3::Zero();
  double r_max = 0.0;
  if (P.size() > 0) {
    lo = Vec3::Constant(INFINITY);
    hi = Vec3::Constant(-INFINITY);
    for (size_t k = 0; k < P.size(); ++k) {
      lo = lo.cwiseMin(P.position[k] - Vec3::Constant(P.radius[k]));
      hi = hi.cwiseMax(P.position[k] + Vec3::Constant(P.radius[k]));
      r_max = std::max(r_max, P.radius[k]);
    }
  }
  const Vec3 margin = (0.1 * (hi - lo)).cwiseMax(2.0 * r_max);
  lo -= margin;
  hi += margin;
  SurfaceMesh mesh;
  std::vector<int32_t> wall_of;
  std::vector<double> stress_of, displacement_of;
  for (size_t w = 0; w < walls.size(); ++w) {
    const size_t added = walls[w]->surface(lo, hi, mesh);
    wall_of.insert(wall_of.end(), added, static_cast<int32_t>(w));
    stress_of.insert(stress_of.end(), added, walls[w]->stress);
    displacement_of.insert(displacement_of.end(), added, walls[w]->displacement);
  }
  set_unit(wg.write("surface_nodes", mesh.nodes), "m");
  set_unit(wg.write("surface_triangles", mesh.triangles, mesh.size(), 3), "1");
  set_unit(wg.write("surface_wall", wall_of), "1");
  set_unit(wg.write("surface_stress", stress_of), "Pa");
  set_unit(wg.write("surface_displacement", displacement_of), "m");
  surface_nodes = mesh.nodes.size();
  return mesh.size();
}

void RunWriter::flush() {
  if (series_) series_->flush();
  file_.flush();
}

void RunWriter::write_xdmf() const {
  // Four temporal collections over the frames, each grid one frame: `particles` (polyvertices),
  // `bonds` (two-node polylines between particle centres), `walls` (triangles) and `cracks` (the
  // broken bonds so far, polyvertices at their midpoints; a frame before the first break has no
  // cracks grid).  ParaView shows them as four blocks with these names.  Paths are relative to
  // the XDMF's own directory, where run.h5 lies.
  std::string x;
  x += "<?xml version=\"1.0\" ?>\n";
  x += "<Xdmf Version=\"3.0\" xmlns:xi=\"http://www.w3.org/2001/XInclude\">\n";
  x += "  <Domain>\n";
  struct Attribute {
    const char* name;
    const char* dataset;  // below the frame group
    int columns;
    const char* number;
    int precision;
  };
  struct Collection {
    const char* name;
    const char* topology;
    int nodes_per_element;
    const char* connectivity, *geometry;
    size_t FrameInfo::*elements;  // per frame; a frame with none has no grid in this collection
    size_t FrameInfo::*points;
    const char* center;           // of the attributes
    std::vector<Attribute> attributes;
  };
  static const Collection collections[] = {
      {"particles", "Polyvertex", 1, "vertex", "position", &FrameInfo::particles, &FrameInfo::particles, "Node",
       {{"radius", "radius", 1, "Float", 8}, {"velocity", "velocity", 3, "Float", 8},
        {"angular_velocity", "angular_velocity", 3, "Float", 8}, {"displacement", "displacement", 3, "Float", 8},
        {"id", "id", 1, "Int", 8}, {"material", "material", 1, "Int", 4}}},
      {"bonds", "Polyline", 2, "bonds/connectivity", "position", &FrameInfo::bonds, &FrameInfo::particles, "Cell",
       {{"sigma", "bonds/sigma", 1, "Float", 8}, {"tau", "bonds/tau", 1, "Float", 8}, {"lambda", "bonds/lambda", 1, "Float", 8}}},
      {"walls", "Triangle", 3, "walls/surface_triangles", "walls/surface_nodes", &FrameInfo::wall_triangles, &FrameInfo::wall_nodes, "Cell",
       {{"wall", "walls/surface_wall", 1, "Int", 4}, {"stress", "walls/surface_stress", 1, "Float", 8},
        {"displacement", "walls/surface_displacement", 1, "Float", 8}}},
      {"cracks", "Polyvertex", 1, "cracks/vertex", "cracks/midpoint", &FrameInfo::cracks, &FrameInfo::cracks, "Node",
       {{"time", "cracks/time", 1, "Float", 8}, {"mode", "cracks/mode", 1, "Int", 4}, {"sigma", "cracks/sigma", 1, "Float", 8},
        {"tau", "cracks/tau", 1, "Float", 8}}},
  };
  auto dims = [](size_t rows, int columns) { return columns == 1 ? std::to_string(rows) : fmt::format("{} {}", rows, columns); };
  for (const Collection& c : collections) {
    bool any = false;
    for (const FrameInfo& f : frames_) {
      const size_t elements = f.*c.elements, points = f.*c.points;
      if (elements == 0) continue;
      const std::string fr = frame_name(f.number);
      auto item = [&](const char* dataset, const std::string& shape, const char* number, int precision) {
        return fmt::format("<DataItem Dimensions=\"{}\" NumberType=\"{}\" Precision=\"{}\" Format=\"HDF\">run.h5:/frames/{}/{}</DataItem>", shape, number,
                           precision, fr, dataset);
      };
      if (!any) x += fmt::format("    <Grid Name=\"{}\" GridType=\"Collection\" CollectionType=\"Temporal\">\n", c.name);
      any = true;
      // the particle grids keep the name frame_NNNNNN
      x += fmt::format("      <Grid Name=\"{}_{}\" GridType=\"Uniform\">\n", c.elements == &FrameInfo::particles ? "frame" : c.name, fr);
      x += fmt::format("        <Time Value=\"{:.17g}\"/>\n", f.time);
      x += fmt::format("        <Information Name=\"step\" Value=\"{}\"/>\n", f.step);
      x += fmt::format("        <Topology TopologyType=\"{}\" NumberOfElements=\"{}\" NodesPerElement=\"{}\">\n          {}\n        </Topology>\n",
                       c.topology, elements, c.nodes_per_element, item(c.connectivity, dims(elements, c.nodes_per_element), "Int", 8));
      x += fmt::format("        <Geometry GeometryType=\"XYZ\">\n          {}\n        </Geometry>\n", item(c.geometry, dims(points, 3), "Float", 8));
      const size_t rows = std::string_view(c.center) == "Node" ? points : elements;
      for (const Attribute& a : c.attributes)
        x += fmt::format("        <Attribute Name=\"{}\" AttributeType=\"{}\" Center=\"{}\">\n          {}\n        </Attribute>\n", a.name,
                         a.columns == 1 ? "Scalar" : "Vector", c.center, item(a.dataset, dims(rows, a.columns), a.number, a.precision));
      x += "      </Grid>\n";
    }
    if (any) x += "    </Grid>\n";
  }
  x += "  </Domain>\n</Xdmf>\n";

  porelab::write_file_atomic(dir_ / "run.xdmf", x);  // a reader sees the old or the new file
}

}  // namespace porescale
