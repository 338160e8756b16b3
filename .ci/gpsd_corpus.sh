#!/usr/bin/env bash
# GPSD's regression corpus of receivers' logs (test/daemon: *.log and GPSD's own decoding,
# *.log.chk; BSD-2-Clause) from Debian's source package, for tests/test_gpsd_corpus.py. Not
# shipped. Prints the corpus folder; exits non-zero (and prints nothing) where it cannot be had.
set -euo pipefail
dir="${1:-/tmp/landnav-gpsd-corpus}"
if [ -d "$dir/test/daemon" ]; then echo "$dir/test/daemon"; exit 0; fi
command -v apt-get >/dev/null 2>&1 || exit 1
work="$(mktemp -d)"
mkdir -p "$work/lists/partial"
printf 'Types: deb-src\nURIs: http://deb.debian.org/debian\nSuites: bookworm\nComponents: main\nSigned-By: /usr/share/keyrings/debian-archive-keyring.gpg\n' > "$work/src.sources"
opts=(-o "Dir::Etc::SourceList=$work/src.sources" -o Dir::Etc::SourceParts=/dev/null -o "Dir::State::Lists=$work/lists")
(cd "$work" && timeout 120 apt-get "${opts[@]}" update -qq && timeout 120 apt-get "${opts[@]}" source --download-only -qq gpsd) >/dev/null 2>&1
tarball="$(ls "$work"/gpsd_*.orig.tar.* 2>/dev/null | head -1)"
[ -n "$tarball" ] || exit 1
mkdir -p "$dir"
tar -xf "$tarball" -C "$dir" --strip-components=1 --wildcards '*/test/daemon/*'
rm -rf "$work"
echo "$dir/test/daemon"
