// Run output directory (docs/outputs.md):
//   DIR/run.h5      attributes `scene` (scene TOML text), `porelab_version`, `created` (UTC, ISO 8601);
//                   series/<column>      one extendible 1-D double dataset per column, attribute `unit`;
//                   frames/NNNNNN/       position (N x 3, m), velocity (N x 3, m/s),
//                                        angular_velocity (N x 3, rad/s), orientation (N x 4, w x y z),
//                                        radius (N, m), id (N, int64), material (N, int32),
//                                        displacement (N x 3, m, since the run's first frame, by id),
//                                        vertex (N, int64, 0..N-1: the XDMF topology);
//                                        attributes time_s, step; every dataset has a `unit`;
//                   frames/NNNNNN/walls/ one row per wall: name, kind, point (m; plane point or
//                                        cylinder axis point), radius (m; NaN for planes),
//                                        force (W x 3, N), normal_force (N), stress (Pa),
//                                        displacement (m), normal_velocity (m/s), contacts; and the
//                                        surfaces as triangles: surface_nodes (M x 3, m),
//                                        surface_triangles (T x 3), per triangle surface_wall (row),
//                                        surface_stress (Pa), surface_displacement (m) (Wall::surface);
//                   frames/NNNNNN/bonds/ the intact bonds (bond/bond_io.h write_bond_frame);
//                   frames/NNNNNN/cracks/ the broken bonds up to this frame (write_bond_breaks) and
//                                        vertex (0..K-1);
//                   bond_breaks/         every broken bond of the run, written at its end (write_bond_breaks);
//                   materials            names of the material indices used by frames/*/material.
//   DIR/series.csv  the same series; header row = column names.
//   DIR/run.xdmf    XDMF 3: four temporal collections over the frames, shown by ParaView as
//                   blocks: `particles` (polyvertices: radius, velocity, angular_velocity,
//                   displacement, id, material), `bonds` (two-node polylines: sigma, tau, lambda),
//                   `walls` (triangles: wall, stress, displacement) and `cracks` (the broken bonds
//                   so far at their midpoints: time, mode, sigma, tau; from the first break on);
//                   tools/paraview_run.py opens it with colours set.
//
// Column names carry their SI unit as suffix after the last '_' (porelab/series.h: "time_s",
// "wall_speed_m_per_s" -> "m/s", "porosity_1").
//
// Crash safety: every call leaves all three files valid.  run.h5 is flushed (H5Fflush) after
// each series row and frame, series.csv is flushed per row, and run.xdmf is rewritten through a
// temporary file and an atomic rename after each frame.  A run killed between calls therefore
// leaves files that open; one killed inside a call may lose that call's data.
#pragma once
#include <filesystem>
#include <memory>
#include <string>
#include <unordered_map>
#include <vector>

#include "core/types.h"
#include "porelab/h5.h"
#include "porelab/series.h"

namespace porescale {

class Simulation;

class RunWriter {
 public:
  // Creates DIR (and parents) and truncates DIR/run.h5 and DIR/series.csv.
  RunWriter(std::filesystem::path dir, const std::string& scene_text);
  ~RunWriter();
  RunWriter(const RunWriter&) = delete;
  RunWriter& operator=(const RunWriter&) = delete;

  // Declares the time-series columns, once (a repeated call with the same names is a no-op).
  void set_series_columns(std::vector<std::string> names_with_units);
  // One value per declared column, in order; flushed to both files unless `flush` is false (then
  // flush() after a block of rows).
  void append_series(const std::vector<double>& row, bool flush = true);
  // Writes frames/NNNNNN for the current state (particles, walls and their surfaces, bonds and
  // the broken bonds so far when the scene has bonds), flushes, then rewrites run.xdmf.
  void write_frame(const Simulation& sim);
  void flush();

  const std::filesystem::path& dir() const { return dir_; }
  porelab::h5::File& file() { return file_; }
  const std::vector<std::string>& series_columns() const { return series_ ? series_->columns() : no_columns_; }
  long series_rows() const { return series_ ? series_->rows() : 0; }
  int frames() const { return static_cast<int>(frames_.size()); }

  // "000042"
  static std::string frame_name(int frame);

 private:
  struct FrameInfo {
    int number;
    double time;
    long step;
    size_t particles;
    size_t bonds = 0, cracks = 0, wall_triangles = 0, wall_nodes = 0;
  };
  // frames/NNNNNN/walls; returns the surface triangles written (their nodes in `surface_nodes`)
  size_t write_walls(porelab::h5::Group& frame, const Simulation& sim, size_t& surface_nodes);
  void write_xdmf() const;

  std::filesystem::path dir_;
  porelab::h5::File file_;
  std::unique_ptr<porelab::SeriesWriter> series_;
  const std::vector<std::string> no_columns_;
  std::vector<FrameInfo> frames_;
  bool materials_written_ = false;
  std::unordered_map<int64_t, Vec3> first_position_;  // by particle id, at the first frame
};

}  // namespace porescale
