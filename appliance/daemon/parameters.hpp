// Parameters the host sets over the link (thesis §3.2.1: thresholds change on the fly):
// one dotted key of bodyboothd.yaml set to a YAML value in the running configuration's
// text. The caller validates the result with parseConfig like any configuration file, so a
// bad value is refused with the same message and the running configuration is kept. The
// file on disk is not changed: a SIGHUP reload returns to it.
#pragma once

#include <string>

namespace bodybooth::daemon {

// The configuration text with `key` ("segmentation.chroma_threshold") set to `value`
// ("9.5"). Throws ConfigError for a malformed key or value, and for keys that only the file
// may change: the booth's identity and spool, and the uplink itself (a wrong value sent over
// the link would cut the link).
std::string setParameter(const std::string& yaml, const std::string& key, const std::string& value);

}  // namespace bodybooth::daemon
