// postProcess(path): reads a results file frame by frame and hands it to post::run. Kept in its
// own file so that code using only the in-memory entry points does not link the HDF5 reader.
#include <filesystem>

#include "post_internal.hpp"

namespace shiprk {

PostSummary postProcess(const std::string& resultsPath, const PostOptions& options) {
  const ResultsReader reader(resultsPath);
  post::Source src;
  src.model = &reader.model();
  src.history = &reader.history();
  src.info = &reader.info();
  src.times = reader.frameTimes();
  src.frame = [&reader](std::size_t i) { return reader.frame(i); };
  src.label = resultsPath;
  src.xdmf = [&](const std::string& path) { post::writeXdmf(reader, resultsPath, path); };
  PostOptions opt = options;
  if (opt.stem.empty()) opt.stem = std::filesystem::path(resultsPath).stem().string();
  return post::run(src, opt);
}

}  // namespace shiprk
