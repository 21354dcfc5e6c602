/* hvt_listen: an outside program that reads a live session, built the way a lab would build its
 * own: the C types come from idl/hvt_types.idl through Cyclone DDS's own generator (idlc, at
 * build time) and the program links libddsc only — nothing of this project's C++ code.
 *
 * It reads every user's HapticState (partitions hvt.user.*) and every TrialResult and prints
 * one line per sample (docs/interop.md lists the topics, partitions and QoS it mirrors):
 *   state user=NAME id=ID role=R mode=M vendor=V seq=N incarnation=I send_ns=T pos=X,Y,Z
 *         force=FX,FY,FZ
 *   result user=NAME trial=N success=S L=L D=D flags=F seq=N t_sim_start=T t_sim_stop=T
 * and at the end one line "summary states=N results=M".
 *
 *   hvt_listen --domain N [--discovery loopback|env] [--every K] [--results R] [--seconds S]
 *
 * --discovery loopback (default) uses the nodes' loopback settings (unicast to 127.0.0.1, no
 * multicast, participant index auto); env leaves Cyclone's configuration to CYCLONEDDS_URI
 * (the vendor's defaults when it is unset: multicast discovery, which finds no node that runs
 * on loopback). --every K prints only the HapticState samples whose sequence number is a
 * multiple of K (1 kHz per user is a lot of lines). It stops after R TrialResults (0: never),
 * after S seconds, or on SIGINT/SIGTERM. Bad arguments: one line on stderr, exit 2. */
#include <errno.h>
#include <math.h>
#include <signal.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "dds/dds.h"
#include "hvt_types.h"

#define MAX_SAMPLES 64

static volatile sig_atomic_t stop_requested = 0;

static void on_signal(int sig) {
  (void)sig;
  stop_requested = 1;
}

struct options {
  long domain;
  int loopback;
  unsigned long long every;
  long results;
  double seconds;
};

static int usage_error(const char* flag, const char* value, const char* accepted) {
  fprintf(stderr, "hvt_listen: %s '%s' is not accepted (accepted: %s)\n", flag, value, accepted);
  return 2;
}

static int parse_number(const char* flag, const char* text, double min, double max, double* out) {
  char* end = NULL;
  errno = 0;
  const double v = strtod(text, &end);
  if (errno != 0 || end == text || *end != '\0' || !isfinite(v) || v < min || v > max) {
    char accepted[96];
    snprintf(accepted, sizeof accepted, "a number from %g to %g", min, max);
    return usage_error(flag, text, accepted);
  }
  *out = v;
  return 0;
}

static int parse_whole(const char* flag, const char* text, double min, double max, double* out) {
  char accepted[96];
  snprintf(accepted, sizeof accepted, "a whole number from %.0f to %.0f", min, max);
  char* end = NULL;
  errno = 0;
  const double v = strtod(text, &end);
  if (errno != 0 || end == text || *end != '\0' || !isfinite(v) || v < min || v > max ||
      v != floor(v)) {
    return usage_error(flag, text, accepted);
  }
  *out = v;
  return 0;
}

/* 0 on success, 2 (after one stderr line) on bad input. */
static int parse_options(int argc, char** argv, struct options* o) {
  o->domain = -1;
  o->loopback = 1;
  o->every = 1;
  o->results = 0;
  o->seconds = 60;
  for (int i = 1; i < argc; ++i) {
    const char* flag = argv[i];
    if (i + 1 >= argc) {
      fprintf(stderr,
              "hvt_listen: '%s' needs a value or is unknown (accepted: --domain N, "
              "--discovery loopback|env, --every K, --results R, --seconds S)\n",
              flag);
      return 2;
    }
    const char* value = argv[++i];
    double v = 0;
    if (strcmp(flag, "--domain") == 0) {
      if (parse_whole(flag, value, 0, 232, &v) != 0) return 2;
      o->domain = (long)v;
    } else if (strcmp(flag, "--discovery") == 0) {
      if (strcmp(value, "loopback") == 0) {
        o->loopback = 1;
      } else if (strcmp(value, "env") == 0) {
        o->loopback = 0;
      } else {
        return usage_error(flag, value, "loopback, env");
      }
    } else if (strcmp(flag, "--every") == 0) {
      if (parse_whole(flag, value, 1, 1e9, &v) != 0) return 2;
      o->every = (unsigned long long)v;
    } else if (strcmp(flag, "--results") == 0) {
      if (parse_whole(flag, value, 0, 1e6, &v) != 0) return 2;
      o->results = (long)v;
    } else if (strcmp(flag, "--seconds") == 0) {
      if (parse_number(flag, value, 0.1, 3600, &v) != 0) return 2;
      o->seconds = v;
    } else {
      return usage_error("flag", flag,
                         "--domain N, --discovery loopback|env, --every K, --results R, "
                         "--seconds S");
    }
  }
  if (o->domain < 0) {
    fprintf(stderr, "hvt_listen: --domain N is required (the nodes' --domain)\n");
    return 2;
  }
  return 0;
}

/* The nodes' loopback discovery (docs/interop.md "Discovery"): the same XML they hand to
 * dds_create_domain. */
static const char* const kLoopbackXml =
    "<CycloneDDS><Domain Id=\"any\"><General>"
    "<Interfaces><NetworkInterface address=\"127.0.0.1\"/></Interfaces>"
    "<AllowMulticast>false</AllowMulticast></General>"
    "<Discovery><ParticipantIndex>auto</ParticipantIndex>"
    "<MaxAutoParticipantIndex>24</MaxAutoParticipantIndex>"
    "<Peers><Peer address=\"127.0.0.1\"/></Peers></Discovery>"
    "<Tracing><Verbosity>severe</Verbosity><OutputFile>stderr</OutputFile></Tracing>"
    "</Domain></CycloneDDS>";

static int fail(const char* what, dds_return_t rc) {
  fprintf(stderr, "hvt_listen: %s: %s\n", what, dds_strretcode(rc));
  return 1;
}

static void print_state(const hvt_msg_HapticState* s) {
  printf(
      "state user=%.16s id=%u role=%d mode=%d vendor=%u seq=%llu incarnation=%llu "
      "send_ns=%lld pos=%.9g,%.9g,%.9g force=%.6g,%.6g,%.6g\n",
      s->user_name, (unsigned)s->user_id, (int)s->role, (int)s->device_mode, (unsigned)s->vendor,
      (unsigned long long)s->sequence_number, (unsigned long long)s->incarnation,
      (long long)s->send_time_ns, s->position[0], s->position[1], s->position[2],
      s->measured_force[0], s->measured_force[1], s->measured_force[2]);
}

static void print_result(const hvt_msg_TrialResult* r) {
  printf(
      "result user=%.16s trial=%u success=%d L=%.6g D=%.6g flags=%u seq=%llu "
      "t_sim_start=%.6g t_sim_stop=%.6g\n",
      r->user_name, (unsigned)r->trial, r->success ? 1 : 0, r->skill_level, r->distance,
      (unsigned)r->flags, (unsigned long long)r->sequence_number, r->t_sim_start, r->t_sim_stop);
}

/* Takes what the reader holds (loaned samples: the padding sequence needs no copy). Returns
 * the number of valid samples, or a negative DDS return code. */
static int take_states(dds_entity_t reader, unsigned long long every) {
  void* buf[MAX_SAMPLES] = {NULL};
  dds_sample_info_t info[MAX_SAMPLES];
  const dds_return_t n = dds_take(reader, buf, info, MAX_SAMPLES, MAX_SAMPLES);
  if (n < 0) return n;
  int valid = 0;
  for (dds_return_t i = 0; i < n; ++i) {
    if (!info[i].valid_data) continue;
    const hvt_msg_HapticState* s = (const hvt_msg_HapticState*)buf[i];
    ++valid;
    if (s->sequence_number % every == 0) print_state(s);
  }
  if (n > 0) {
    const dds_return_t rc = dds_return_loan(reader, buf, n);
    if (rc < 0) return rc;
  }
  return valid;
}

static int take_results(dds_entity_t reader) {
  void* buf[MAX_SAMPLES] = {NULL};
  dds_sample_info_t info[MAX_SAMPLES];
  const dds_return_t n = dds_take(reader, buf, info, MAX_SAMPLES, MAX_SAMPLES);
  if (n < 0) return n;
  int valid = 0;
  for (dds_return_t i = 0; i < n; ++i) {
    if (!info[i].valid_data) continue;
    ++valid;
    print_result((const hvt_msg_TrialResult*)buf[i]);
  }
  if (n > 0) {
    const dds_return_t rc = dds_return_loan(reader, buf, n);
    if (rc < 0) return rc;
  }
  return valid;
}

/* Requested QoS, compatible with what the writers offer (docs/interop.md "Topics and QoS"):
 * state best effort, volatile; results reliable, transient-local, keep-last 64 (a late joiner
 * gets the stored results). History depth is the reader's own: the writers keep the last
 * state sample only, but this reader keeps 64 per user so that samples arriving between two
 * takes are not overwritten (keep-last 1 here read about a quarter of them on a loaded
 * machine). */
static dds_qos_t* reader_qos(int reliable) {
  dds_qos_t* q = dds_create_qos();
  if (reliable) {
    dds_qset_reliability(q, DDS_RELIABILITY_RELIABLE, DDS_MSECS(100));
    dds_qset_durability(q, DDS_DURABILITY_TRANSIENT_LOCAL);
    dds_qset_history(q, DDS_HISTORY_KEEP_LAST, 64);
  } else {
    dds_qset_reliability(q, DDS_RELIABILITY_BEST_EFFORT, 0);
    dds_qset_durability(q, DDS_DURABILITY_VOLATILE);
    dds_qset_history(q, DDS_HISTORY_KEEP_LAST, 64);
  }
  return q;
}

static int run_listener(const struct options* o) {
  if (o->loopback) {
    const dds_entity_t dom = dds_create_domain((dds_domainid_t)o->domain, kLoopbackXml);
    if (dom < 0) return fail("dds_create_domain", dom);
  }
  const dds_entity_t participant = dds_create_participant((dds_domainid_t)o->domain, NULL, NULL);
  if (participant < 0) return fail("dds_create_participant", participant);
  const dds_entity_t state_topic =
      dds_create_topic(participant, &hvt_msg_HapticState_desc, "hvt_haptic_state", NULL, NULL);
  const dds_entity_t result_topic =
      dds_create_topic(participant, &hvt_msg_TrialResult_desc, "hvt_trial_result", NULL, NULL);
  if (state_topic < 0) return fail("dds_create_topic hvt_haptic_state", state_topic);
  if (result_topic < 0) return fail("dds_create_topic hvt_trial_result", result_topic);

  /* Every user's state partition; not hvt.presence.* (a node's presence beacon). */
  dds_qos_t* sq = dds_create_qos();
  const char* parts[] = {"hvt.user.*"};
  dds_qset_partition(sq, 1, parts);
  const dds_entity_t state_sub = dds_create_subscriber(participant, sq, NULL);
  dds_delete_qos(sq);
  if (state_sub < 0) return fail("dds_create_subscriber", state_sub);

  dds_qos_t* q = reader_qos(0);
  const dds_entity_t states = dds_create_reader(state_sub, state_topic, q, NULL);
  dds_delete_qos(q);
  q = reader_qos(1);
  const dds_entity_t results = dds_create_reader(participant, result_topic, q, NULL);
  dds_delete_qos(q);
  if (states < 0) return fail("dds_create_reader hvt_haptic_state", states);
  if (results < 0) return fail("dds_create_reader hvt_trial_result", results);

  const dds_entity_t ws = dds_create_waitset(participant);
  const dds_entity_t c1 = dds_create_readcondition(states, DDS_ANY_STATE);
  const dds_entity_t c2 = dds_create_readcondition(results, DDS_ANY_STATE);
  if (ws < 0 || c1 < 0 || c2 < 0) return fail("dds_create_waitset", ws < 0 ? ws : c1 < 0 ? c1 : c2);
  dds_return_t rc = dds_waitset_attach(ws, c1, states);
  if (rc >= 0) rc = dds_waitset_attach(ws, c2, results);
  if (rc < 0) return fail("dds_waitset_attach", rc);

  long long n_states = 0, n_results = 0;
  const dds_time_t deadline = dds_time() + (dds_duration_t)(o->seconds * 1e9);
  int status = 0;
  while (!stop_requested && dds_time() < deadline && (o->results == 0 || n_results < o->results)) {
    rc = dds_waitset_wait(ws, NULL, 0, DDS_MSECS(100));
    if (rc < 0) {
      status = fail("dds_waitset_wait", rc);
      break;
    }
    const int s = take_states(states, o->every);
    const int r = take_results(results);
    if (s < 0 || r < 0) {
      status = fail("dds_take", s < 0 ? s : r);
      break;
    }
    n_states += s;
    n_results += r;
    fflush(stdout);
  }
  printf("summary states=%lld results=%lld\n", n_states, n_results);
  fflush(stdout);
  rc = dds_delete(participant);
  if (rc < 0 && status == 0) status = fail("dds_delete", rc);
  return status;
}

int main(int argc, char** argv) {
  struct options o;
  const int bad = parse_options(argc, argv, &o);
  if (bad != 0) return bad;
  signal(SIGINT, on_signal);
  signal(SIGTERM, on_signal);
  return run_listener(&o);
}
