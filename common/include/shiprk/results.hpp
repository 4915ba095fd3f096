// Results of a run: frames of fields, histories at gauges, energies, run metadata.
// HDF5 layout in docs/file-formats.md (kind "shiprk-results"). Frames are appended while
// the run goes, so memory does not grow with the number of frames.
#pragma once

#include <cstdint>
#include <memory>
#include <string>
#include <vector>

#include "shiprk/model.hpp"

namespace shiprk {

/// One output time. Particle fields are physical values û_I = Σ_J N_J(X_I) u_J (RK shape
/// functions do not interpolate). Cell fields are per stress point.
struct Frame {
  double time = 0.0;                     ///< [s]
  std::vector<double> displacement;      ///< 3N [m], physical
  std::vector<double> velocity;          ///< 3N [m/s], physical
  std::vector<double> fiber;             ///< 3K current fibers (per membership), unit
  std::vector<double> plasticStrainMid;  ///< M, equivalent plastic strain at ζ = 0 (or nearest)
  std::vector<double> plasticStrainMax;  ///< M, max over thickness points
  std::vector<double> misesMid;          ///< M [Pa]
  std::vector<double> misesMax;          ///< M [Pa]
  std::vector<double> thicknessStrain;   ///< M, ε33 at mid-surface from σ33 = 0
  std::vector<double> particlePlasticStrainMax;  ///< N, area-weighted max of adjacent cells
};

/// Sampled histories (every historyInterval).
struct History {
  std::vector<double> time;                ///< [s]
  std::vector<double> kineticEnergy;       ///< [J]
  std::vector<double> internalEnergy;      ///< [J] elastic + plastic work of stresses
  std::vector<double> plasticDissipation;  ///< [J]
  std::vector<double> externalWork;        ///< [J]
  std::vector<double> timeStep;            ///< [s]
  /// Optional (empty in files of older versions): the hourglass control's share of
  /// internalEnergy, and the rotational part of kineticEnergy (fibers, with the inertia as
  /// scaled) [J]. Diagnostics: both stay small in a sound run.
  std::vector<double> hourglassEnergy;
  std::vector<double> rotationalKineticEnergy;
  /// Optional: the load factor of each sample, where the time column is not one (the static
  /// analysis with arc length, whose time is the step number) [-].
  std::vector<double> loadFactor;
  std::vector<std::string> gaugeNames;
  std::vector<int> gaugeParticle;   ///< particle nearest to each gauge position
  std::vector<Vec3> gaugePosition;  ///< requested position [m]
  /// gaugeDisplacement[g] holds 3 values per sample (physical displacement [m]).
  std::vector<std::vector<double>> gaugeDisplacement;
  std::vector<std::vector<double>> gaugeVelocity;  ///< [m/s]
};

struct RunInfo {
  std::string version;
  std::string sceneText, sceneHash;
  std::string buildFlags;
  int threads = 1;
  long steps = 0;
  double wallSeconds = 0.0;
  double timeStep = 0.0;            ///< Δt used [s]
  double stableTimeStep = 0.0;      ///< estimated stable Δt [s]
  double endTime = 0.0;             ///< [s]
  std::string status = "complete";  ///< "complete", "stopped: <why>"
  double energyImbalance = 0.0;     ///< |E_kin + E_int − W_ext| / max(W_ext, E_max)
  // Not stored in results files:
  int signal = 0;          ///< the signal that stopped the run after a checkpoint; 0 if none
  long restartedFrom = 0;  ///< the checkpoint's step when the run continued one; 0 if none
  /// Distributed runs: the slowest rank's compute time in the steps over the mean (1: none).
  double loadImbalance = 1.0;
};

/// XDMF cell type codes of /model/cells/xdmf_mixed.
inline constexpr int kXdmfTriangle = 4;
inline constexpr int kXdmfQuadrilateral = 5;

/// Writes a results file: to PATH.tmp while the run goes, renamed to PATH by close().
/// A run that dies leaves no PATH (or the old one).
class ResultsWriter {
 public:
  ResultsWriter(const std::string& path, const ParticleModel& model);
  ~ResultsWriter();  ///< without close(): removes the temporary file
  ResultsWriter(const ResultsWriter&) = delete;
  ResultsWriter& operator=(const ResultsWriter&) = delete;
  void appendFrame(const Frame& frame);
  /// Writes histories and run info, checksums, flushes, renames. Throws shiprk::Error on I/O
  /// failure.
  void close(const History& history, const RunInfo& info);

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

/// Reads a results file; refuses other schema versions and corrupted files with a message.
class ResultsReader {
 public:
  explicit ResultsReader(const std::string& path);
  ~ResultsReader();
  const ParticleModel& model() const;
  const History& history() const;
  const RunInfo& info() const;
  std::size_t numFrames() const;
  std::vector<double> frameTimes() const;
  /// The HDF5 path of frame i's group, e.g. "/frames/000003".
  std::string frameGroup(std::size_t i) const;
  /// Names of the datasets frame i holds (a subset of the fields of docs/file-formats.md).
  std::vector<std::string> frameDatasets(std::size_t i) const;
  /// Whether /model/cells/xdmf_mixed is there (files of older versions lack it).
  bool hasXdmfTopology() const;
  /// Reads frame i; its datasets are checked against their checksums as they are read.
  Frame frame(std::size_t i) const;
  /// Reads every frame to check its checksums (the constructor checks the model, histories,
  /// attributes and the root checksum, not the frame data). Throws shiprk::Error on a mismatch.
  void verify() const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

/// Particle model files (kind "shiprk-model"), written atomically.
void writeModel(const std::string& path, const ParticleModel& model);
ParticleModel readModel(const std::string& path);

/// "shiprk-model", "shiprk-results", "shiprk-checkpoint", or throws naming what the file is not.
std::string fileKind(const std::string& path);

/// A flat file of named float64 / int64 arrays and string attributes (kind "shiprk-checkpoint"):
/// the solver's checkpoints and the frames of a run in progress. Written to PATH.tmp, sealed
/// with the shiprk header (whole-file hash), synced and renamed to PATH by commit(), so PATH is
/// the previous file until the new one is complete.
class RecordWriter {
 public:
  /// `content` says what the record holds ("explicit-state", "frame"), checked by readers.
  RecordWriter(const std::string& path, const std::string& content);
  /// The same file written by every rank of an MPI communicator together (parallel HDF5,
  /// MPI-IO; `mpiComm` its MPI_Comm_c2f handle, −1: this process alone): every call is
  /// collective, with the same names and sizes on every rank; doubles() and integers() write
  /// rank 0's data, text() rank 0's value, rows() each rank's part. The file is the one the
  /// serial writer writes (datasets, header, hash); rank 0 seals and renames it. Needs
  /// parallelAvailable().
  RecordWriter(const std::string& path, const std::string& content, int mpiComm);
  /// Whether this build's HDF5 is parallel (the Open MPI flavour, cmake -DSHIPRK_MPI=ON).
  static bool parallelAvailable();
  ~RecordWriter();  ///< without commit(): removes PATH.tmp
  RecordWriter(const RecordWriter&) = delete;
  RecordWriter& operator=(const RecordWriter&) = delete;
  /// `count` doubles from `data` (any trivially copyable array of doubles, e.g. a struct of them).
  void doubles(const std::string& name, const void* data, std::size_t count);
  /// Entries [offset, offset + count) of a 1-D dataset of `total` doubles, from `mine`: this
  /// rank's part (its ranks' parts must cover the dataset); in a serial record the whole array.
  void rows(const std::string& name, const double* mine, std::size_t offset, std::size_t count,
            std::size_t total);
  void integers(const std::string& name, const std::vector<std::int64_t>& v);
  void text(const std::string& name, const std::string& value);
  /// Flush, close, seal, fsync, rename. Throws shiprk::Error naming the file on I/O failure.
  void commit();

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

/// Reads a RecordWriter file; the whole-file hash is checked before HDF5 opens it.
class RecordReader {
 public:
  explicit RecordReader(const std::string& path);
  ~RecordReader();
  const std::string& content() const;
  bool has(const std::string& name) const;
  /// Exactly `count` doubles into `out`; a dataset of another length is an error.
  void doubles(const std::string& name, void* out, std::size_t count) const;
  std::vector<double> doubles(const std::string& name) const;
  std::vector<std::int64_t> integers(const std::string& name) const;
  std::string text(const std::string& name) const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

/// One frame as a record file (content "frame"), for runs that assemble their results at the end.
void writeFrameFile(const std::string& path, const Frame& frame);
Frame readFrameFile(const std::string& path);

/// Bytes of shiprk files (models, results, records) this process has written so far.
std::uint64_t bytesWritten();

}  // namespace shiprk
