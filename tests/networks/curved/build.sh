#!/bin/sh
# Builds curved.net.xml next to the plain-XML inputs (the net is generated, not committed).
# Usage: sh tests/networks/curved/build.sh [OUTPUT.net.xml]   (default: curved.net.xml in this folder)
set -eu
here=$(cd "$(dirname "$0")" && pwd)
out=${1:-"$here/curved.net.xml"}
: "${SUMO_HOME:=/usr/share/sumo}"
export SUMO_HOME
netconvert \
    --node-files "$here/curved.nod.xml" \
    --edge-files "$here/curved.edg.xml" \
    --connection-files "$here/curved.con.xml" \
    --tllogic-files "$here/curved.tll.xml" \
    --offset.disable-normalization true \
    --no-turnarounds true \
    --junctions.limit-turn-speed -1 \
    --output-file "$out"
