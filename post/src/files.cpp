// Writing the post stage's files so that nothing half-written is left behind: every file goes
// through PATH.tmp and a rename, and a failed write removes its temporary and throws
// WriteError (the `shiprk` command's write-failure exit status), naming the file.
#include <vtkCallbackCommand.h>
#include <vtkCommand.h>
#include <vtkErrorCode.h>
#include <vtkExecutive.h>

#include <cerrno>
#include <cstring>
#include <filesystem>
#include <fstream>

#include "post_internal.hpp"
#include "shiprk/error.hpp"

namespace shiprk::post {

namespace {

void removeQuietly(const std::string& path) {
  std::error_code ec;
  std::filesystem::remove(path, ec);
}

void onVtkError(vtkObject*, unsigned long, void* clientData, void* callData) {
  auto* text = static_cast<std::string*>(clientData);
  if (callData != nullptr) *text = static_cast<const char*>(callData);
}

}  // namespace

void writeFileAtomically(const std::string& path, const std::function<void(std::ostream&)>& body) {
  const std::string tmp = path + ".tmp";
  std::ofstream out(tmp);
  if (!out) {
    const std::string why = std::strerror(errno);
    removeQuietly(tmp);
    throw WriteError(path + ": cannot open " + tmp + " for writing: " + why);
  }
  body(out);
  out.flush();
  const int err = errno;
  out.close();
  if (!out) {
    removeQuietly(tmp);
    throw WriteError(path + ": write failed (" + std::strerror(err) +
                     "), expected room on the disk");
  }
  commitTemporary(tmp, path);
}

void commitTemporary(const std::string& tmp, const std::string& path) {
  std::error_code ec;
  std::filesystem::rename(tmp, path, ec);
  if (ec) {
    removeQuietly(tmp);
    throw WriteError(path + ": cannot rename from " + tmp + ": " + ec.message());
  }
}

void writeWithVtk(vtkAlgorithm* writer, const std::function<bool()>& write, const std::string& tmp,
                  const std::string& path) {
  // VTK prints its errors to stderr and carries on; catch the text instead, for one message.
  std::string vtkText;
  auto observer = vtkSmartPointer<vtkCallbackCommand>::New();
  observer->SetCallback(onVtkError);
  observer->SetClientData(&vtkText);
  vtkExecutive* executive = writer->GetExecutive();  // reports the writer's failure again
  const unsigned long tag = writer->AddObserver(vtkCommand::ErrorEvent, observer);
  const unsigned long executiveTag = executive->AddObserver(vtkCommand::ErrorEvent, observer);
  errno = 0;
  const bool ok = write();
  const int err = errno;
  writer->RemoveObserver(tag);
  executive->RemoveObserver(executiveTag);
  const unsigned long code = writer->GetErrorCode();
  if (!ok || code != vtkErrorCode::NoError || !std::filesystem::exists(tmp)) {
    removeQuietly(tmp);
    std::string why = code != vtkErrorCode::NoError ? vtkErrorCode::GetStringFromErrorCode(code)
                                                    : std::string("the writer failed");
    if (err != 0) why += ": " + std::string(std::strerror(err));
    throw WriteError(path + ": cannot write (" + why +
                     "), expected room on the disk and a "
                     "writable folder");
  }
  commitTemporary(tmp, path);
}

}  // namespace shiprk::post
