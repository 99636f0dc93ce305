#!/usr/bin/env bash
# DDS Security material for a VIL session (Cyclone DDS builtin plugins, OMG DDS Security 1.1).
#   tools/vil-security.sh init DIR [--days N] [--domains MIN-MAX]
# makes, with openssl:
#   DIR/ca/          the project CA (ca.pem, ca_key.pem): keep ca_key.pem off the car
#   DIR/governance.xml, DIR/server/permissions.xml, DIR/car/permissions.xml (the signed inputs)
#   DIR/server/, DIR/car/  one identity each: identity_ca.pem, permissions_ca.pem,
#                          governance.p7s, identity.pem, identity_key.pem, permissions.p7s
# Use:  ecovil serve ... --security DIR/server      ecovil_standin ... --security DIR/car
#
# Governance: no unauthenticated participant joins; discovery, liveliness and every ecovil_* topic
# encrypted (AES-GCM: encrypted and authenticated) with read and write access control.
# Permissions: only "car" may write ecovil_ego_state; only "server" may write
# ecovil_surroundings, ecovil_spat, ecovil_ego_reference, ecovil_session_status; each reads what
# the other writes; everything else is denied.
set -euo pipefail
# (Cyclone 0.10's XML parser refuses two sibling elements on one line, e.g. <min>..</min><max>..</max>:
# every element below has a line of its own.)

usage() { echo "usage: $0 init DIR [--days N] [--domains MIN-MAX]" >&2; exit 2; }
[ $# -ge 2 ] && [ "$1" = init ] || usage
dir="$2"; shift 2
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
mkdir -p "$dir/ca" "$dir/server" "$dir/car"
chmod 700 "$dir/ca"
cd "$dir"

subj_ca="/C=DE/O=ecovil/CN=ecovil project CA"
not_before="$(date -u +%Y-%m-%dT%H:%M:%S)"
not_after="$(date -u -d "+$days days" +%Y-%m-%dT%H:%M:%S)"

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

topics() { for t in "$@"; do printf '            <topic>%s</topic>\n' "$t"; done; }
permissions() {  # name subject "publish topics" "subscribe topics"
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
        <publish>
          <topics>
$(topics $3)
          </topics>
        </publish>
        <subscribe>
          <topics>
$(topics $4)
          </topics>
        </subscribe>
      </allow_rule>
      <default>DENY</default>
    </grant>
  </permissions>
</dds>
EOF
}

server_out="ecovil_surroundings ecovil_spat ecovil_ego_reference ecovil_session_status"
car_out="ecovil_ego_state"
for who in server car; do
  subj="/C=DE/O=ecovil/CN=$who"
  openssl req -new -newkey ec -pkeyopt ec_paramgen_curve:prime256v1 -nodes \
    -keyout "$who/identity_key.pem" -out "$who/identity.csr" -subj "$subj" 2> /dev/null
  openssl x509 -req -days "$days" -in "$who/identity.csr" -CA ca/ca.pem -CAkey ca/ca_key.pem \
    -CAcreateserial -CAserial ca/ca.srl -out "$who/identity.pem" 2> /dev/null
  rm -f "$who/identity.csr"
  chmod 600 "$who/identity_key.pem"
  if [ "$who" = server ]; then
    permissions server "C=DE,O=ecovil,CN=server" "$server_out" "$car_out" > server/permissions.xml
  else
    permissions car "C=DE,O=ecovil,CN=car" "$car_out" "$server_out" > car/permissions.xml
  fi
  openssl smime -sign -in "$who/permissions.xml" -text -out "$who/permissions.p7s" \
    -signer ca/ca.pem -inkey ca/ca_key.pem
  openssl smime -sign -in governance.xml -text -out "$who/governance.p7s" -signer ca/ca.pem -inkey ca/ca_key.pem
  cp ca/ca.pem "$who/identity_ca.pem"
  cp ca/ca.pem "$who/permissions_ca.pem"
done
echo "vil-security: CA, governance, permissions and identities server, car in $(pwd)"
