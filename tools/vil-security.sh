#!/usr/bin/env bash
# DDS Security material for a VIL session (Cyclone DDS builtin plugins, OMG DDS Security 1.1).
#   tools/vil-security.sh init DIR [--days N] [--domains MIN-MAX]
#   tools/vil-security.sh add-car DIR NAME [--days N]   one more car identity, DIR/cars/NAME:
#       its own certificate (subject CN=NAME) and permissions of that subject (write the ego state
#       only, and only in the DDS partition car_NAME; read the server's topics), signed by DIR's
#       CA. `ecovil serve --ego-subject NAME` reads the ego state in car_NAME only.
# makes, with openssl:
#   DIR/ca/          the project CA (ca.pem, ca_key.pem): keep ca_key.pem off the car
#   DIR/governance.xml, DIR/server/permissions.xml, DIR/car/permissions.xml (the signed inputs)
#   DIR/server/, DIR/car/  one identity each: identity_ca.pem, permissions_ca.pem,
#                          governance.p7s, identity.pem, identity_key.pem, permissions.p7s
# Use:  ecovil serve ... --security DIR/server      ecovil_standin ... --security DIR/car
#
# Governance: no unauthenticated participant joins; discovery, liveliness and every ecovil_* topic
# encrypted (AES-GCM: encrypted and authenticated) with read and write access control.
# Permissions: only "car" (default partition) and the cars of add-car (partition car_NAME each)
# may write ecovil_ego_state; the server reads it in the default partition and car_*; only "server" may write
# ecovil_surroundings, ecovil_spat, ecovil_ego_reference, ecovil_session_status; each reads what
# the other writes; everything else is denied.
set -euo pipefail
# (Cyclone 0.10's XML parser refuses two sibling elements on one line, e.g. <min>..</min><max>..</max>:
# every element below has a line of its own.)

usage() {
  echo "usage: $0 init DIR [--days N] [--domains MIN-MAX]" >&2
  echo "       $0 add-car DIR NAME [--days N]" >&2
  exit 2
}
[ $# -ge 2 ] && { [ "$1" = init ] || [ "$1" = add-car ]; } || usage
cmd="$1"
dir="$2"; shift 2
car_name=""
if [ "$cmd" = add-car ]; then
  [ $# -ge 1 ] || usage
  car_name="$1"; shift
  # The name is the certificate's CN and the permissions' grant name: letters, digits, '_' '-'.
  if ! [[ "$car_name" =~ ^[A-Za-z0-9_-]{1,64}$ ]] || [ "$car_name" = server ] || [ "$car_name" = ca ]; then
    echo "$0: add-car: '$car_name' is not a car name (1..64 of A-Z a-z 0-9 _ -, not server or ca)" >&2
    exit 2
  fi
fi
days=3650
# Every id `ecovil serve --domain` accepts (bridge::kMaxDomainId): Cyclone 0.10 refuses a governance
# with ids above 230.
domains="0-230"
while [ $# -gt 0 ]; do
  case "$1" in
    --days) days="$2"; shift 2 ;;
    --domains) domains="$2"; shift 2 ;;
    *) usage ;;
  esac
done
command -v openssl > /dev/null || { echo "$0: openssl not found (apt-get install openssl)" >&2; exit 1; }
dmin="${domains%-*}"; dmax="${domains#*-}"
if ! [[ "$domains" == *-* && "$dmin" =~ ^[0-9]{1,3}$ && "$dmax" =~ ^[0-9]{1,3}$ ]] ||
  [ "$((10#$dmin))" -gt "$((10#$dmax))" ] || [ "$((10#$dmax))" -gt 230 ]; then
  echo "$0: --domains: '$domains' is not MIN-MAX with 0 <= MIN <= MAX <= 230 (the DDS domain ids ecovil serve accepts)" >&2
  exit 2
fi
dmin="$((10#$dmin))"; dmax="$((10#$dmax))"
if [ "$cmd" = add-car ]; then
  # The domains of the existing governance (init's --domains), the CA of init.
  [ -f "$dir/ca/ca_key.pem" ] && [ -f "$dir/governance.xml" ] ||
    { echo "$0: add-car: $dir has no CA and governance: run '$0 init $dir' first" >&2; exit 1; }
  dmin="$(sed -n 's:.*<min>\([0-9]*\)</min>.*:\1:p' "$dir/governance.xml" | head -1)"
  dmax="$(sed -n 's:.*<max>\([0-9]*\)</max>.*:\1:p' "$dir/governance.xml" | head -1)"
else
  mkdir -p "$dir/ca" "$dir/server" "$dir/car"
fi
chmod 700 "$dir/ca"
cd "$dir"

subj_ca="/C=DE/O=ecovil/CN=ecovil project CA"
not_before="$(date -u +%Y-%m-%dT%H:%M:%S)"
not_after="$(date -u -d "+$days days" +%Y-%m-%dT%H:%M:%S)"

if [ "$cmd" = init ]; then
# ---- CA (identity CA and permissions CA are the same project CA)
openssl req -x509 -newkey ec -pkeyopt ec_paramgen_curve:prime256v1 -nodes -days "$days" \
  -keyout ca/ca_key.pem -out ca/ca.pem -subj "$subj_ca" 2> /dev/null
chmod 600 ca/ca_key.pem

# ---- governance
cat > governance.xml <<EOF
<?xml version="1.0" encoding="UTF-8"?>
<dds xmlns:xsi="http://www.w3.org/2001/XMLSchema-instance"
     xsi:noNamespaceSchemaLocation="http://www.omg.org/spec/DDS-SECURITY/20170901/omg_shared_ca_governance.xsd">
  <domain_access_rules>
    <domain_rule>
      <domains>
        <id_range>
          <min>$dmin</min>
          <max>$dmax</max>
        </id_range>
      </domains>
      <allow_unauthenticated_participants>false</allow_unauthenticated_participants>
      <enable_join_access_control>true</enable_join_access_control>
      <discovery_protection_kind>ENCRYPT</discovery_protection_kind>
      <liveliness_protection_kind>ENCRYPT</liveliness_protection_kind>
      <rtps_protection_kind>NONE</rtps_protection_kind>
      <topic_access_rules>
        <topic_rule>
          <topic_expression>ecovil_*</topic_expression>
          <enable_discovery_protection>true</enable_discovery_protection>
          <enable_liveliness_protection>true</enable_liveliness_protection>
          <enable_read_access_control>true</enable_read_access_control>
          <enable_write_access_control>true</enable_write_access_control>
          <metadata_protection_kind>ENCRYPT</metadata_protection_kind>
          <data_protection_kind>ENCRYPT</data_protection_kind>
        </topic_rule>
        <topic_rule>
          <topic_expression>*</topic_expression>
          <enable_discovery_protection>true</enable_discovery_protection>
          <enable_liveliness_protection>true</enable_liveliness_protection>
          <enable_read_access_control>true</enable_read_access_control>
          <enable_write_access_control>true</enable_write_access_control>
          <metadata_protection_kind>ENCRYPT</metadata_protection_kind>
          <data_protection_kind>ENCRYPT</data_protection_kind>
        </topic_rule>
      </topic_access_rules>
    </domain_rule>
  </domain_access_rules>
</dds>
EOF
fi

topics() { for t in "$@"; do printf '            <topic>%s</topic>\n' "$t"; done; }
# One publish or subscribe criterion: rule KIND "topics" ["partitions"]. Without partitions the
# criterion covers the default partition only (OMG DDS Security 1.1, 9.4.1.3.2.3); partition
# names may be fnmatch patterns (car_*), never expanded here.
rule() {
  local kind="$1" parts=()
  read -r -a parts <<< "${3-}"
  echo "        <$kind>"
  echo "          <topics>"
  topics $2
  echo "          </topics>"
  if [ "${#parts[@]}" -gt 0 ]; then
    echo "          <partitions>"
    for p in "${parts[@]}"; do printf '            <partition>%s</partition>\n' "$p"; done
    echo "          </partitions>"
  fi
  echo "        </$kind>"
}
permissions() {  # name subject "publish rules" "subscribe rules" (rule's output)
  cat <<EOF
<?xml version="1.0" encoding="UTF-8"?>
<dds xmlns:xsi="http://www.w3.org/2001/XMLSchema-instance"
     xsi:noNamespaceSchemaLocation="http://www.omg.org/spec/DDS-SECURITY/20170901/omg_shared_ca_permissions.xsd">
  <permissions>
    <grant name="ecovil_$1">
      <subject_name>$2</subject_name>
      <validity>
        <not_before>$not_before</not_before>
        <not_after>$not_after</not_after>
      </validity>
      <allow_rule>
        <domains>
          <id_range>
            <min>$dmin</min>
            <max>$dmax</max>
          </id_range>
        </domains>
$3
$4
      </allow_rule>
      <default>DENY</default>
    </grant>
  </permissions>
</dds>
EOF
}

server_out="ecovil_surroundings ecovil_spat ecovil_ego_reference ecovil_session_status"
car_out="ecovil_ego_state"
# The ego state's partitions (issue 21): car NAME publishes it in car_NAME only; the generic car of
# init in the default partition; the server reads it in the default partition and in car_*
# (`ecovil serve --ego-subject NAME` reads car_NAME only, so DDS Security refuses every identity
# but car NAME's there).
server_rules="$(rule publish "$server_out")"
server_reads="$(rule subscribe "$car_out")
$(rule subscribe "$car_out" "car_*")"
car_reads="$(rule subscribe "$server_out")"
# add-car NAME: one more car identity, DIR/cars/NAME, its own certificate (CN=NAME) and signed
# permissions for that subject: publish the ego state only, read the server's topics.
if [ "$cmd" = add-car ]; then
  who="cars/$car_name"
  [ -e "$who" ] && { echo "$0: add-car: $dir/$who exists (one identity per car name)" >&2; exit 1; }
  mkdir -p "$who"
  openssl req -new -newkey ec -pkeyopt ec_paramgen_curve:prime256v1 -nodes \
    -keyout "$who/identity_key.pem" -out "$who/identity.csr" -subj "/C=DE/O=ecovil/CN=$car_name" 2> /dev/null
  openssl x509 -req -days "$days" -in "$who/identity.csr" -CA ca/ca.pem -CAkey ca/ca_key.pem \
    -CAcreateserial -CAserial ca/ca.srl -out "$who/identity.pem" 2> /dev/null
  rm -f "$who/identity.csr"
  chmod 600 "$who/identity_key.pem"
  permissions "car_$car_name" "C=DE,O=ecovil,CN=$car_name" \
    "$(rule publish "$car_out" "car_$car_name")" "$car_reads" > "$who/permissions.xml"
  openssl smime -sign -in "$who/permissions.xml" -text -out "$who/permissions.p7s" \
    -signer ca/ca.pem -inkey ca/ca_key.pem
  openssl smime -sign -in governance.xml -text -out "$who/governance.p7s" -signer ca/ca.pem -inkey ca/ca_key.pem
  cp ca/ca.pem "$who/identity_ca.pem"
  cp ca/ca.pem "$who/permissions_ca.pem"
  echo "vil-security: car identity CN=$car_name in $(pwd)/$who (ecovil_standin --security $(pwd)/$who --car $car_name; ecovil serve --security $(pwd)/server --ego-subject $car_name)"
  exit 0
fi
for who in server car; do
  subj="/C=DE/O=ecovil/CN=$who"
  openssl req -new -newkey ec -pkeyopt ec_paramgen_curve:prime256v1 -nodes \
    -keyout "$who/identity_key.pem" -out "$who/identity.csr" -subj "$subj" 2> /dev/null
  openssl x509 -req -days "$days" -in "$who/identity.csr" -CA ca/ca.pem -CAkey ca/ca_key.pem \
    -CAcreateserial -CAserial ca/ca.srl -out "$who/identity.pem" 2> /dev/null
  rm -f "$who/identity.csr"
  chmod 600 "$who/identity_key.pem"
  if [ "$who" = server ]; then
    permissions server "C=DE,O=ecovil,CN=server" "$server_rules" "$server_reads" > server/permissions.xml
  else
    permissions car "C=DE,O=ecovil,CN=car" "$(rule publish "$car_out")" "$car_reads" > car/permissions.xml
  fi
  openssl smime -sign -in "$who/permissions.xml" -text -out "$who/permissions.p7s" \
    -signer ca/ca.pem -inkey ca/ca_key.pem
  openssl smime -sign -in governance.xml -text -out "$who/governance.p7s" -signer ca/ca.pem -inkey ca/ca_key.pem
  cp ca/ca.pem "$who/identity_ca.pem"
  cp ca/ca.pem "$who/permissions_ca.pem"
done
echo "vil-security: CA, governance, permissions and identities server, car in $(pwd)"
