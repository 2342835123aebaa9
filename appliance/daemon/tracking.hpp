// The booth's tracking mode on the wire: the host's StartTracking carries a stored scan's
// tracking model; each tracked frame goes back as a TrackedFrame as soon as it is measured.
#pragma once

#include "appliance/booth/session.hpp"
#include "appliance/vision/tracking.hpp"
#include "common/wire/bodybooth.pb.h"

namespace bodybooth::daemon {

// Throws std::invalid_argument naming the field that is missing or out of range.
vision::TrackingModel trackingModelOf(const wire::v1::TrackingModel& m);
booth::TrackingLimits trackingLimitsOf(const wire::v1::StartTracking& start);

// Six JointAngle entries: left then right (the subject's), shoulder, elbow, wrist.
wire::v1::TrackedFrame trackedFrameOf(uint64_t request_id, int index, int64_t sensor_timestamp_ns,
                                      const vision::BodyTrack& track);

}  // namespace bodybooth::daemon
