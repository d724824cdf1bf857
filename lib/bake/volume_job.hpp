#pragma once
// Private to lib/bake: what bake_job.cpp (2D jobs) and volume_job.cpp (3D jobs) share.

#include <string>
#include <vector>

#include "bake/bake_job.hpp"

namespace texgraph {

/// A job refused (its error logged, when there is one) with `status`.
inline JobResult refused(JobLog& log, const std::string& message, JobStatus status = JobStatus::BadInput) {
    log.error(message);
    JobResult r;
    r.status = status;
    return r;
}
inline JobResult refused(JobStatus status) {
    JobResult r;
    r.status = status;
    return r;
}

/// A job with a --size WxHxD, after bake_job() has parsed its --set values: VDB grids, slice
/// atlases, image stacks or a DDS volume texture.
JobResult bake_volume_job(const BakeSettings& settings, const std::vector<ParameterOverride>& overrides,
                          const ProgramSource& source, JobLog& log, ReportJson& report);

}  // namespace texgraph
