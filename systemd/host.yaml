# bodybooth-host serve configuration (/etc/bodybooth/host.yaml). Keys marked (required)
# must be set; unknown keys are an error. Restart the service to apply a change
# (`systemctl restart bodybooth-host`): scans already received are kept and finished.

# Names this host to the booths (and in their logs).
host_id: host-1

# Address and TCP port the booths connect to (0.0.0.0: every interface; :: for IPv6).
listen: 0.0.0.0
port: 7410

# The scan store (required): scans/<scan id>/ per scan and index.sqlite, the index of scans
# with their booth and status (received, reconstructing, done, failed, retrying).
store_dir: /var/lib/bodybooth-host/store

# The camera file from `bodybooth-host calibrate` (required unless workers is 0).
cameras: /var/lib/bodybooth-host/cameras.json

# Certificates from `bodybooth-certs` (required): the booths' CA, and this host's own.
tls:
  ca: /etc/bodybooth/pki/ca.crt
  cert: /etc/bodybooth/pki/host-1.crt
  key: /etc/bodybooth/pki/host-1.key
  # The revocation list (`bodybooth-certs revoke DIR NAME` writes DIR/crl.pem): a booth it
  # lists is refused, and `systemctl reload bodybooth-host` closes its link if it is up.
  # crl: /etc/bodybooth/pki/crl.pem

# Scans reconstructed in parallel (each takes one core for about a second); 0 stores scans
# only (reconstruct them later with `bodybooth-host reconstruct`).
workers: 2

# Texture-map scans that carry colour images.
textured: true

# The local control socket of `bodybooth-host booths|scans|booth` ("" = none).
control_socket: /run/bodybooth/host.sock

# A booth silent this long (booths send a heartbeat every few seconds) is disconnected.
idle_timeout_ms: 15000

# Booth links open at once, in all and from one address; more are refused before any TLS.
# A peer may send only small frames until it has said which booth it is (its certificate's
# name), so each stranger's connection costs the host little memory.
max_connections: 256
max_connections_per_address: 16

# What the store keeps of each person, and for how long (0 days: kept until erased). The
# booth's camera frames (raw/) are only needed to look into a failed scan; the views' colour
# and overlay photographs only to texture-map the model again. Erase one person's scan with
# `bodybooth-host scans erase ID`. The sweep runs at the start and every sweep_interval_ms,
# and logs what it removed.
retention:
  raw_after_model: true   # raw/ removed once the model is made
  raw_days: 30            # … and from any scan after this many days
  colour_days: 0
  scan_days: 0            # whole scans erased after this many days
  sweep_interval_ms: 3600000

# When the host's own storage or memory fails (the store full or read-only), a scan being
# reconstructed is kept "retrying" and tried again after retry_first_ms, the wait doubling up
# to retry_max_ms (also across restarts); booths are told to come back after the same waits.
retry_first_ms: 5000
retry_max_ms: 600000

# The operator's web console (docs/console.md, docs/operators-guide.md): HTTPS with the
# host's certificate above, on this address and port. Add users with
# `bodybooth-host users add NAME --role viewer|operator|admin` (the password on stdin); they
# are kept, hashed, in `users` (default: <store_dir>/users). A session ends after
# session_idle_ms without a request. Remove the section to run without a console.
web:
  listen: 0.0.0.0
  port: 7443
  session_idle_ms: 1800000
