#pragma once
// The files of report/ (the page's template, scripts and styles, the vendored three.js and uPlot
// with their licences), compiled into the library by cmake/embed_files.cmake: the generated
// report_assets.cpp holds each file's bytes as an array. Private to mixedloop::io.

#include <cstddef>
#include <string>

namespace mixedloop {
namespace detail {

struct EmbeddedFile {
  const char* name;  ///< the path under report/, e.g. "vendor/three/three.core.min.js"
  const unsigned char* data;
  std::size_t size;
};

extern const EmbeddedFile kReportAssets[];
extern const std::size_t kReportAssetCount;

/// The contents of the embedded file `name`; throws std::logic_error if it is not embedded (a
/// build error).
std::string reportAsset(const std::string& name);

}  // namespace detail
}  // namespace mixedloop
