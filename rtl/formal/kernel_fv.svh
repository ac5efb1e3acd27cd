// Shared by the kernel harnesses of rtl/formal/: reset at the start, then the caller's side of a
// kernel's valid/ready input (held and unchanged until taken) and configuration that does not
// change while a kernel runs, as assumptions; the kernel's own assertions (gv_assert.svh) are
// what yosys-smtbmc proves. FV_INPUT(valid, ready, data) and FV_STABLE(x) are used inside the
// harness module, which has clk_i and rst_ni.
`ifndef KERNEL_FV_SVH
`define KERNEL_FV_SVH

`define FV_RESET \
  initial assume (!rst_ni); \
  logic fv_started_q = 1'b0; \
  always @(posedge clk_i) begin \
    fv_started_q <= 1'b1; \
    if (fv_started_q) assume (rst_ni); \
  end

`define FV_INPUT(valid, ready, data) \
  always @(posedge clk_i) if (rst_ni && $past(rst_ni) && $past((valid) && !(ready))) \
    assume ((valid) && (data) == $past(data));

`define FV_STABLE(x) \
  always @(posedge clk_i) if ($past(rst_ni)) assume ((x) == $past(x));

// FV_COVER_STALL(valid, ready): the proof is not vacuous: within the depth, a result is held
// by back-pressure and then taken (yosys-smtbmc -c must reach it).
`define FV_COVER_STALL(valid, ready) \
  always @(posedge clk_i) if (rst_ni && $past(rst_ni) && $past((valid) && !(ready))) \
    cover ((valid) && (ready));

`endif
