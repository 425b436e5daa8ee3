#include "terrain/gdal_common.hpp"

#include <gdal_priv.h>

#include <mutex>

namespace lunarsite::terrain {

void register_gdal() {
  static std::once_flag once;
  std::call_once(once, [] { GDALAllRegister(); });
}

CplErrorCapture::CplErrorCapture() { CPLPushErrorHandlerEx(&CplErrorCapture::handler, this); }
CplErrorCapture::~CplErrorCapture() { CPLPopErrorHandler(); }

void CPL_STDCALL CplErrorCapture::handler(CPLErr level, CPLErrorNum, const char* msg) {
  auto* self = static_cast<CplErrorCapture*>(CPLGetErrorHandlerUserData());
  if (self && msg && level >= CE_Failure) self->last_ = msg;
}

std::string CplErrorCapture::message(const std::string& fallback) const { return last_.empty() ? fallback : last_; }

std::string identify_crs(const OGRSpatialReference& srs, int& percent) {
  int n = 0;
  int* confidence = nullptr;
  percent = 0;
  OGRSpatialReferenceH* matches = srs.FindMatches(nullptr, &n, &confidence);
  std::string id;
  if (matches && n > 0 && confidence && confidence[0] >= 50) {
    percent = confidence[0];
    const auto* best = OGRSpatialReference::FromHandle(matches[0]);
    const char* auth = best->GetAuthorityName(nullptr);
    const char* code = best->GetAuthorityCode(nullptr);
    if (auth && code) id = std::string(auth) + ":" + code;
  }
  if (matches) OSRFreeSRSArray(matches);
  CPLFree(confidence);
  return id;
}

}  // namespace lunarsite::terrain
