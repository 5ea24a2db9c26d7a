/*
 * dlpc350_emu: an emulator of the TI DLPC350 (LightCrafter 4500) USB command
 * protocol, answering on the device side of a Linux f_hid gadget
 * (/dev/hidg0), for the emulated scanner head (tests/emulated-head).
 *
 * Protocol (docs/hardware.md §1): 64-byte HID reports, no report
 * IDs. A message is [flags][seq][len LSB][len MSB][CMD3][CMD2][data...],
 * len counting the two command bytes and the data, multi-byte fields
 * LSB-first. flags: bit7 read, bit6 reply wanted, bit5 error (set by the
 * device), bits 2:0 destination. A message longer than one report continues
 * in further 64-byte reports of raw payload. A reply is
 * [flags echoed | error][seq echoed][len LSB][len MSB][data...]: the data of
 * a read, nothing for a write's acknowledgement. Unknown commands, writes of
 * the wrong length and commands the controller forces to fail are NACKed
 * (bit 5) when a reply is wanted.
 *
 * The emulated controller keeps every register written and returns it on
 * read; validation (1A:1A) checks the exposure/frame period and the pattern
 * LUT and reports busy (bit 7) for the first reads; start (1A:24 <- 2) in
 * pattern mode starts the trigger outputs: TRIG_OUT_1 pulses once per
 * programmed frame period (rising at the frame start, active for the
 * exposure but at most the period less 1 ms, polarity from 1A:1D), TRIG_OUT_2
 * at the start of each pass through the pattern LUT. The outputs are
 * gpio-sim input lines, driven through their sysfs "pull" attribute.
 *
 * Control FIFO (--ctl), one command per line:
 *   silent           read requests but answer none (host timeouts)
 *   answer           answer again
 *   nack CC:DD       fail every command CMD2:CMD3 = CC:DD (hex)
 *   nack-clear       stop failing commands
 *   busy N           validation stays busy for N reads (default 2)
 *   dump             write the register state to the log
 * Log (--log): one line per message received and per trigger edge, with
 * CLOCK_MONOTONIC times in ns, so a check can compare the command sequence
 * and the edge times with what the host saw.
 *
 * Usage: dlpc350_emu --hidg /dev/hidg0 [--ctl FIFO] [--log FILE]
 *                    [--trig1 PULLPATH] [--trig2 PULLPATH]
 */
#define _GNU_SOURCE
#include <errno.h>
#include <fcntl.h>
#include <inttypes.h>
#include <poll.h>
#include <signal.h>
#include <stdarg.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>
#include <unistd.h>

#define REPORT 64		/* bytes per HID report */
#define MSG_MAX 512		/* HID_MESSAGE_MAX_SIZE of TI's SDK */
#define HDR 4			/* flags, seq, len LSB, len MSB */
#define FLAG_READ 0x80
#define FLAG_REPLY 0x40
#define FLAG_NACK 0x20
#define LUT_MAX 128		/* pattern LUT entries (mailbox offset 0..127) */
#define REG_MAX 32		/* longest register kept (firmware tag) */
#define CMD(c2, c3) ((uint16_t)((c2) << 8 | (c3)))

/* The commands the emulated controller knows (docs/hardware.md §1.3). min/max:
 * accepted write data lengths (bytes after the command); rlen: bytes a read
 * returns (0 = not readable). */
struct reg {
	uint16_t cmd;
	const char *name;
	uint8_t min, max, rlen;
	uint8_t val[REG_MAX];
};

static struct reg regs[] = {
	{ CMD(0x1A, 0x00), "INPUT_SOURCE", 1, 1, 1, { 0 } },
	{ CMD(0x1A, 0x02), "PIXEL_FORMAT", 1, 1, 1, { 0 } },
	{ CMD(0x1A, 0x03), "PORT_CLOCK", 1, 1, 1, { 0 } },
	{ CMD(0x1A, 0x04), "FPD_MODE", 1, 1, 1, { 0 } },
	{ CMD(0x1A, 0x05), "PWM_INVERT", 1, 1, 1, { 0 } },
	{ CMD(0x1A, 0x07), "LED_ENABLE", 1, 1, 1, { 0x08 } },
	{ CMD(0x1A, 0x37), "CHANNEL_SWAP", 1, 1, 1, { 0 } },
	{ CMD(0x07, 0x1C), "VIDEO_SIGNAL_STATUS", 0, 0, 28, { 0 } },
	{ CMD(0x1A, 0x0A), "HW_STATUS", 0, 0, 1, { 0x01 } },
	{ CMD(0x1A, 0x0B), "SYS_STATUS", 0, 0, 1, { 0x01 } },
	{ CMD(0x1A, 0x0C), "MAIN_STATUS", 0, 0, 1, { 0 } },
	{ CMD(0x1A, 0x1A), "VALIDATE", 1, 1, 1, { 0 } },
	{ CMD(0x1A, 0x1B), "DISPLAY_MODE", 1, 1, 1, { 0 } },
	{ CMD(0x1A, 0x1D), "TRIG_OUT1", 3, 3, 3, { 0, 0xBB, 0xBB } },
	{ CMD(0x1A, 0x1E), "TRIG_OUT2", 2, 3, 3, { 0, 0xBB, 0xBB } },
	{ CMD(0x1A, 0x22), "PAT_DATA_SOURCE", 1, 1, 1, { 3 } },
	{ CMD(0x1A, 0x23), "PAT_TRIGGER_MODE", 1, 1, 1, { 0 } },
	{ CMD(0x1A, 0x24), "PAT_START_STOP", 1, 1, 1, { 0 } },
	{ CMD(0x1A, 0x29), "PAT_EXPOSURE_PERIOD", 8, 8, 8,
	  { 0x1B, 0x41, 0, 0, 0x1B, 0x41, 0, 0 } },	/* 16667 us, 16667 us */
	{ CMD(0x1A, 0x31), "PAT_LUT_CONFIG", 4, 4, 4, { 0 } },
	{ CMD(0x1A, 0x32), "MBOX_OFFSET", 1, 1, 1, { 0 } },
	{ CMD(0x1A, 0x33), "MBOX_CONTROL", 1, 1, 1, { 0 } },
	{ CMD(0x1A, 0x34), "MBOX_DATA", 1, 255, 0, { 0 } },
	{ CMD(0x1A, 0x35), "TRIG_IN1_DELAY", 4, 4, 4, { 0 } },
	{ CMD(0x1A, 0x38), "GPIO_CONFIG", 2, 2, 2, { 0 } },
	{ CMD(0x0B, 0x01), "LED_CURRENT", 3, 3, 3, { 0x97, 0x78, 0x7D } },
	{ CMD(0x02, 0x00), "POWER_CONTROL", 1, 1, 1, { 0 } },
	/* application, API, software config, sequence config revisions:
	 * [patch LSB][patch MSB][minor][major] each; application 4.4.0 */
	{ CMD(0x02, 0x05), "VERSION", 0, 0, 16,
	  { 0, 0, 4, 4, 0, 0, 0, 3, 0, 0, 0, 1, 0, 0, 0, 1 } },
	{ CMD(0x1A, 0xFF), "FIRMWARE_TAG", 0, 0, 32, "DLPC350 EMULATED (libfringe)" },
	{ CMD(0x10, 0x08), "FLIP_LONG", 1, 1, 1, { 0 } },
	{ CMD(0x10, 0x09), "FLIP_SHORT", 1, 1, 1, { 0 } },
	{ CMD(0x10, 0x0A), "BUFFER_FREEZE", 1, 1, 1, { 0 } },
	{ CMD(0x12, 0x03), "TEST_PATTERN", 1, 1, 1, { 0 } },
	{ CMD(0x08, 0x02), "SW_RESET", 0, 1, 0, { 0 } },
};
#define NREGS (sizeof(regs) / sizeof(regs[0]))

static struct {
	int hidg, ctl, log;
	const char *trig_path[2];
	int silent;
	int nack_cmd;			/* forced failure, -1 = none */
	int busy_reads, busy_left;	/* validation busy polls */
	uint8_t lut[LUT_MAX][3];	/* pattern LUT, 24-bit entries LSB-first */
	unsigned lut_written;		/* entries written since the mailbox opened */
	int running;			/* pattern sequence started */
	int64_t next_frame_ns, fall1_ns, fall2_ns;
	uint64_t frames;
	int validated;			/* validation passed since the last change */
} st;

static volatile sig_atomic_t quit;

static int64_t now_ns(void)
{
	struct timespec ts;

	clock_gettime(CLOCK_MONOTONIC, &ts);
	return (int64_t)ts.tv_sec * 1000000000 + ts.tv_nsec;
}

static void logf_(const char *fmt, ...) __attribute__((format(printf, 1, 2)));
static void logf_(const char *fmt, ...)
{
	char line[1024];
	va_list ap;
	int n;

	n = snprintf(line, sizeof(line), "%" PRId64 " ", now_ns());
	va_start(ap, fmt);
	n += vsnprintf(line + n, sizeof(line) - (size_t)n - 1, fmt, ap);
	va_end(ap);
	if (n > (int)sizeof(line) - 2)
		n = (int)sizeof(line) - 2;
	line[n++] = '\n';
	if (st.log >= 0 && write(st.log, line, (size_t)n) < 0)
		st.log = -1;
}

static struct reg *find(uint16_t cmd)
{
	for (size_t i = 0; i < NREGS; i++)
		if (regs[i].cmd == cmd)
			return &regs[i];
	return NULL;
}

static uint32_t le32(const uint8_t *p)
{
	return (uint32_t)p[0] | (uint32_t)p[1] << 8 | (uint32_t)p[2] << 16 | (uint32_t)p[3] << 24;
}

/* --- trigger outputs ------------------------------------------------------ */

static void trig_set(int which, int active)
{
	const struct reg *r = find(which == 0 ? CMD(0x1A, 0x1D) : CMD(0x1A, 0x1E));
	int level = r->val[0] & 1 ? !active : active;	/* byte 0 bit 0: invert */
	const char *v = level ? "pull-up" : "pull-down";
	int fd;

	if (!st.trig_path[which])
		return;
	fd = open(st.trig_path[which], O_WRONLY);
	if (fd < 0 || write(fd, v, strlen(v)) < 0)
		logf_("ERROR trig%d %s: %s", which + 1, st.trig_path[which], strerror(errno));
	if (fd >= 0)
		close(fd);
}

static uint32_t period_us(void)
{
	return le32(find(CMD(0x1A, 0x29))->val + 4);
}

static uint32_t exposure_us(void)
{
	return le32(find(CMD(0x1A, 0x29))->val);
}

static unsigned lut_entries(void)
{
	return (unsigned)find(CMD(0x1A, 0x31))->val[0] + 1;
}

static void seq_stop(const char *why)
{
	if (st.running)
		logf_("STOP %s after %" PRIu64 " frames", why, st.frames);
	st.running = 0;
	st.fall1_ns = st.fall2_ns = 0;
	trig_set(0, 0);
	trig_set(1, 0);
	find(CMD(0x1A, 0x0C))->val[0] &= (uint8_t)~0x02;
}

static void seq_start(void)
{
	if (find(CMD(0x1A, 0x1B))->val[0] != 1) {
		logf_("WARN start ignored: not in pattern display mode");
		return;
	}
	if (!st.validated)
		logf_("WARN start without a passing validation");
	st.running = 1;
	st.frames = 0;
	st.next_frame_ns = now_ns() + 1000000;	/* first frame 1 ms after start */
	find(CMD(0x1A, 0x0C))->val[0] |= 0x02;	/* sequencer running */
	logf_("START period_us=%u exposure_us=%u lut_entries=%u", period_us(), exposure_us(), lut_entries());
}

/* Runs the trigger edges that are due; returns the time of the next one. */
static int64_t seq_tick(void)
{
	int64_t t = now_ns(), next;
	int64_t p = (int64_t)period_us() * 1000;
	int64_t w = (int64_t)exposure_us() * 1000;

	if (!st.running)
		return 0;
	if (w > p - 1000000)
		w = p - 1000000;
	if (w < 1000000)
		w = 1000000;
	if (st.fall1_ns && t >= st.fall1_ns) {
		trig_set(0, 0);
		st.fall1_ns = 0;
	}
	if (st.fall2_ns && t >= st.fall2_ns) {
		trig_set(1, 0);
		st.fall2_ns = 0;
	}
	if (t >= st.next_frame_ns) {
		int64_t t0 = now_ns(), t1;
		int sequence_start = st.frames % lut_entries() == 0;

		trig_set(0, 1);
		t1 = now_ns();
		if (sequence_start)
			trig_set(1, 1);
		logf_("TRIG1 frame=%" PRIu64 " t0=%" PRId64 " t1=%" PRId64 "%s", st.frames, t0, t1,
		      sequence_start ? " TRIG2" : "");
		st.fall1_ns = t0 + w;
		if (sequence_start)
			st.fall2_ns = t0 + 1000000;
		st.frames++;
		st.next_frame_ns += p;
		if (st.next_frame_ns < t)	/* fell behind (TCG): skip, do not burst */
			st.next_frame_ns = t + p;
	}
	next = st.next_frame_ns;
	if (st.fall1_ns && st.fall1_ns < next)
		next = st.fall1_ns;
	if (st.fall2_ns && st.fall2_ns < next)
		next = st.fall2_ns;
	return next;
}

/* --- validation ---------------------------------------------------------- */

/* Result bits as the programmer's guide lists them: bit 0 exposure or frame
 * period invalid, bit 1 pattern numbers invalid (LUT), bit 7 busy. */
static uint8_t validate(void)
{
	uint32_t e = exposure_us(), p = period_us();
	uint8_t r = 0;
	unsigned n = lut_entries();

	if (p == 0 || e > p || (e != p && p - e < 230))
		r |= 0x01;
	if (st.lut_written < n)
		r |= 0x02;
	for (unsigned i = 0; i < n && i < LUT_MAX; i++) {
		uint32_t v = (uint32_t)st.lut[i][0] | (uint32_t)st.lut[i][1] << 8 | (uint32_t)st.lut[i][2] << 16;
		unsigned pat = (v >> 2) & 0x3F, depth = (v >> 8) & 0x0F;

		if (depth < 1 || depth > 8 || pat > 25)
			r |= 0x02;
	}
	return r;
}

/* --- messages ------------------------------------------------------------- */

static void send_reply(uint8_t flags, uint8_t seq, const uint8_t *data, unsigned len)
{
	uint8_t msg[MSG_MAX + HDR] = { 0 };
	unsigned total = HDR + len, off = 0;

	msg[0] = flags;
	msg[1] = seq;
	msg[2] = (uint8_t)(len & 0xFF);
	msg[3] = (uint8_t)(len >> 8);
	if (len)
		memcpy(msg + HDR, data, len);
	do {	/* one report, then raw continuation reports */
		uint8_t rep[REPORT] = { 0 };
		unsigned n = total - off < REPORT ? total - off : REPORT;
		struct pollfd pfd = { .fd = st.hidg, .events = POLLOUT };

		memcpy(rep, msg + off, n);
		/* The previous reply may still wait for the host: f_hid takes
		 * one report at a time. Give the host 2 s, then drop it. */
		if (poll(&pfd, 1, 2000) <= 0 || write(st.hidg, rep, REPORT) != REPORT) {
			logf_("ERROR reply seq=%02X dropped: %s", seq, errno ? strerror(errno) : "host not reading");
			return;
		}
		off += n;
	} while (off < total);
}

static void handle(const uint8_t *m, unsigned len)
{
	uint8_t flags = m[0], seq = m[1];
	unsigned plen = (unsigned)m[2] | (unsigned)m[3] << 8;
	uint16_t cmd = CMD(m[5], m[4]);
	const uint8_t *d = m + HDR + 2;
	unsigned dlen = plen >= 2 ? plen - 2 : 0;
	int rd = !!(flags & FLAG_READ), want = !!(flags & FLAG_REPLY);
	struct reg *r = find(cmd);
	char hex[3 * 64 + 4] = "";
	const char *verdict = "ACK";
	uint8_t out[REG_MAX];
	unsigned olen = 0;

	(void)len;
	for (unsigned i = 0; i < dlen && i < 64; i++)
		sprintf(hex + 3 * i, "%s%02X", i ? " " : "", d[i]);
	if (dlen > 64)
		strcat(hex, " ..");

	if (plen < 2 || !r || (rd && !r->rlen)) {
		verdict = "NACK unknown";
	} else if (st.nack_cmd == cmd) {
		verdict = "NACK forced";
	} else if (rd) {
		olen = r->rlen;
		memcpy(out, r->val, olen);
		if (cmd == CMD(0x1A, 0x1A) && st.busy_left > 0) {
			st.busy_left--;
			out[0] = 0x80;
		}
		verdict = "DATA";
	} else if (dlen < r->min || dlen > r->max) {
		verdict = "NACK length";
	} else if (cmd == CMD(0x1A, 0x34)) {	/* mailbox data */
		const struct reg *ctl = find(CMD(0x1A, 0x33));
		struct reg *offr = find(CMD(0x1A, 0x32));

		if (ctl->val[0] == 2 && dlen % 3 == 0) {
			for (unsigned i = 0; i + 3 <= dlen; i += 3) {
				if (offr->val[0] >= LUT_MAX)
					break;
				memcpy(st.lut[offr->val[0]], d + i, 3);
				offr->val[0]++;
				st.lut_written++;
			}
			st.validated = 0;
		} else if (ctl->val[0] == 0) {
			verdict = "NACK mailbox closed";
		}
	} else {
		memcpy(r->val, d, dlen);
		switch (cmd) {
		case CMD(0x1A, 0x33):	/* mailbox open/close */
			if (d[0] == 2) {
				st.lut_written = 0;
				find(CMD(0x1A, 0x32))->val[0] = 0;
			}
			break;
		case CMD(0x1A, 0x1A):	/* validate */
			r->val[0] = validate();
			st.validated = r->val[0] == 0;
			st.busy_left = st.busy_reads;
			break;
		case CMD(0x1A, 0x24):	/* start / pause / stop */
			if (d[0] == 2)
				seq_start();
			else
				seq_stop(d[0] == 1 ? "pause" : "stop");
			break;
		case CMD(0x02, 0x00):	/* power: 1 = standby */
			if (d[0] == 1)
				seq_stop("standby");
			break;
		case CMD(0x1A, 0x1D):
		case CMD(0x1A, 0x1E):
			if (!st.running)
				trig_set(cmd == CMD(0x1A, 0x1D) ? 0 : 1, 0);
			break;
		case CMD(0x1A, 0x1B):	/* what validation covers changed */
		case CMD(0x1A, 0x22):
		case CMD(0x1A, 0x23):
		case CMD(0x1A, 0x29):
		case CMD(0x1A, 0x31):
			st.validated = 0;
			break;
		default:
			break;
		}
	}
	logf_("CMD seq=%02X flags=%02X cmd=%02X:%02X %s %s len=%u [%s] -> %s%s%s", seq, flags, m[5], m[4],
	      r ? r->name : "?", rd ? "R" : "W", dlen, hex, verdict, st.silent ? " (silent)" : "",
	      want ? "" : " (no reply wanted)");
	if (!want || st.silent)
		return;
	if (strncmp(verdict, "NACK", 4) == 0)
		send_reply((uint8_t)(flags | FLAG_NACK), seq, NULL, 0);
	else
		send_reply(flags, seq, out, olen);
}

/* --- control -------------------------------------------------------------- */

static void control(char *line)
{
	unsigned a, b;
	int n;

	line[strcspn(line, "\r\n")] = 0;
	if (!*line)
		return;
	if (strcmp(line, "silent") == 0)
		st.silent = 1;
	else if (strcmp(line, "answer") == 0)
		st.silent = 0;
	else if (sscanf(line, "nack %x:%x", &a, &b) == 2)
		st.nack_cmd = CMD(a & 0xFF, b & 0xFF);
	else if (strcmp(line, "nack-clear") == 0)
		st.nack_cmd = -1;
	else if (sscanf(line, "busy %d", &n) == 1 && n >= 0)
		st.busy_reads = n;
	else if (strcmp(line, "dump") == 0) {
		for (size_t i = 0; i < NREGS; i++) {
			char hex[3 * REG_MAX + 1] = "";
			unsigned l = regs[i].rlen ? regs[i].rlen : regs[i].max;

			for (unsigned j = 0; j < l && j < 16; j++)
				sprintf(hex + 3 * j, "%s%02X", j ? " " : "", regs[i].val[j]);
			logf_("REG %02X:%02X %s [%s]", regs[i].cmd >> 8, regs[i].cmd & 0xFF, regs[i].name, hex);
		}
	} else {
		logf_("CTL unknown '%s'", line);
		return;
	}
	logf_("CTL %s", line);
}

static void on_signal(int sig)
{
	(void)sig;
	quit = 1;
}

int main(int argc, char **argv)
{
	const char *hidg = NULL, *ctl = NULL, *log = NULL;
	uint8_t msg[MSG_MAX + REPORT];
	unsigned have = 0, need = 0;
	char ctlbuf[256];
	size_t ctllen = 0;

	memset(&st, 0, sizeof(st));
	st.hidg = st.ctl = st.log = -1;
	st.nack_cmd = -1;
	st.busy_reads = 2;
	for (int i = 1; i + 1 < argc; i += 2) {
		if (strcmp(argv[i], "--hidg") == 0)
			hidg = argv[i + 1];
		else if (strcmp(argv[i], "--ctl") == 0)
			ctl = argv[i + 1];
		else if (strcmp(argv[i], "--log") == 0)
			log = argv[i + 1];
		else if (strcmp(argv[i], "--trig1") == 0)
			st.trig_path[0] = argv[i + 1];
		else if (strcmp(argv[i], "--trig2") == 0)
			st.trig_path[1] = argv[i + 1];
		else {
			fprintf(stderr, "dlpc350_emu: unknown option %s\n", argv[i]);
			return 2;
		}
	}
	if (!hidg) {
		fprintf(stderr, "usage: dlpc350_emu --hidg /dev/hidgN [--ctl FIFO] [--log FILE] [--trig1 P] [--trig2 P]\n");
		return 2;
	}
	st.hidg = open(hidg, O_RDWR | O_NONBLOCK);
	if (st.hidg < 0) {
		fprintf(stderr, "dlpc350_emu: %s: %s\n", hidg, strerror(errno));
		return 1;
	}
	/* O_RDWR: the FIFO never reports end-of-file when a writer closes. */
	if (ctl && (st.ctl = open(ctl, O_RDWR | O_NONBLOCK)) < 0) {
		fprintf(stderr, "dlpc350_emu: %s: %s\n", ctl, strerror(errno));
		return 1;
	}
	if (log && (st.log = open(log, O_WRONLY | O_CREAT | O_APPEND, 0644)) < 0) {
		fprintf(stderr, "dlpc350_emu: %s: %s\n", log, strerror(errno));
		return 1;
	}
	signal(SIGTERM, on_signal);
	signal(SIGINT, on_signal);
	signal(SIGPIPE, SIG_IGN);
	trig_set(0, 0);
	trig_set(1, 0);
	logf_("READY %s", hidg);

	while (!quit) {
		struct pollfd pfd[2] = { { .fd = st.hidg, .events = POLLIN }, { .fd = st.ctl, .events = POLLIN } };
		int64_t next = seq_tick(), wait_ns = next ? next - now_ns() : 1000000000;
		struct timespec to;
		int r;

		if (wait_ns < 0)
			wait_ns = 0;
		to.tv_sec = (time_t)(wait_ns / 1000000000);
		to.tv_nsec = (long)(wait_ns % 1000000000);
		r = ppoll(pfd, st.ctl >= 0 ? 2 : 1, &to, NULL);
		if (r < 0 && errno != EINTR) {
			logf_("ERROR poll: %s", strerror(errno));
			break;
		}
		if (r <= 0)
			continue;
		if (pfd[1].revents & POLLIN) {
			ssize_t n = read(st.ctl, ctlbuf + ctllen, sizeof(ctlbuf) - 1 - ctllen);
			char *nl;

			if (n > 0) {
				ctllen += (size_t)n;
				ctlbuf[ctllen] = 0;
				while ((nl = strchr(ctlbuf, '\n'))) {
					*nl = 0;
					control(ctlbuf);
					memmove(ctlbuf, nl + 1, ctllen - (size_t)(nl + 1 - ctlbuf) + 1);
					ctllen -= (size_t)(nl + 1 - ctlbuf);
				}
				if (ctllen == sizeof(ctlbuf) - 1)
					ctllen = 0;
			}
		}
		if (pfd[0].revents & (POLLERR | POLLHUP)) {
			/* the gadget is unbound: wait for it to come back */
			usleep(100000);
			continue;
		}
		if (pfd[0].revents & POLLIN) {
			uint8_t rep[REPORT];
			ssize_t n = read(st.hidg, rep, sizeof(rep));

			if (n < 0) {
				if (errno != EAGAIN && errno != EINTR) {
					logf_("ERROR read: %s", strerror(errno));
					usleep(100000);
				}
				continue;
			}
			if (n == 0)
				continue;
			if (need == 0) {	/* a new message: header first */
				unsigned plen;

				if (n < HDR + 2) {
					logf_("ERROR short report (%zd bytes)", n);
					continue;
				}
				plen = (unsigned)rep[2] | (unsigned)rep[3] << 8;
				if (plen > MSG_MAX - HDR) {
					logf_("ERROR message length %u too long; report dropped", plen);
					if (rep[0] & FLAG_REPLY && !st.silent)
						send_reply((uint8_t)(rep[0] | FLAG_NACK), rep[1], NULL, 0);
					continue;
				}
				need = HDR + plen;
				have = 0;
			}
			memcpy(msg + have, rep, (size_t)n);
			have += (unsigned)n;
			if (have >= need) {
				handle(msg, need);
				need = have = 0;
			}
		}
	}
	seq_stop("exit");
	logf_("EXIT");
	return 0;
}
