/* A DDS Security access-control plugin for the per-car identity tests (issue 21): Cyclone's
 * builtin plugin (the path in ECOVIL_REAL_DDS_AC) with its check of the participant's OWN writers
 * switched off, as a car running a modified library would have. Everything else (its
 * permissions, handshake, the checks of remote entities) is the builtin plugin's: the test shows
 * that the server's side refuses a writer whose signed permissions do not grant its partition,
 * whatever the writer's own library let it create. Test fixture only; never installed. */
#include <dds/security/dds_security_api.h>
#include <dlfcn.h>
#include <stdio.h>
#include <stdlib.h>

static void* g_real;

static DDS_Security_boolean AllowOwnWriter(
    dds_security_access_control* instance, const DDS_Security_PermissionsHandle permissions,
    const DDS_Security_DomainId domain_id, const DDS_Security_char* topic_name,
    const DDS_Security_Qos* writer_qos, const DDS_Security_PartitionQosPolicy* partition,
    const DDS_Security_DataTags* data_tag, DDS_Security_SecurityException* ex) {
  (void)instance, (void)permissions, (void)domain_id, (void)topic_name, (void)writer_qos;
  (void)partition, (void)data_tag, (void)ex;
  return true;
}

int init_access_control(const char* argument, void** context, struct ddsi_domaingv* gv) {
  const char* path = getenv("ECOVIL_REAL_DDS_AC");
  g_real = path != NULL ? dlopen(path, RTLD_NOW) : NULL;
  if (g_real == NULL) {
    fprintf(stderr, "permissive_ac: ECOVIL_REAL_DDS_AC: cannot load '%s'\n",
            path != NULL ? path : "(unset)");
    return -1;
  }
  plugin_init real_init = (plugin_init)dlsym(g_real, "init_access_control");
  if (real_init == NULL) return -1;
  const int rc = real_init(argument, context, gv);
  if (rc == 0) ((dds_security_access_control*)*context)->check_create_datawriter = &AllowOwnWriter;
  return rc;
}

int finalize_access_control(void* context) {
  int (*real_finalize)(void*) = (int (*)(void*))dlsym(g_real, "finalize_access_control");
  return real_finalize != NULL ? real_finalize(context) : -1;
}
