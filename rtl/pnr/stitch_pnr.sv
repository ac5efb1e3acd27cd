// Place-and-route harness of kernel `stitch` for the iCE40 UP5K (scripts/hardware.sh): its input
// bits come from a shift register loaded through one pin and its output bits are registered and
// folded into one pin, so the kernel's paths are timed register to register, nothing is optimised
// away, and the design needs four pins.
module stitch_pnr (
  input  logic clk_i,
  input  logic rst_ni,
  input  logic scan_i,
  output logic fold_o
);

  logic [23:0] in_q;
  logic        in_ready, out_valid;
  logic [15:0] out_data;
  logic [4:0]  out_count;
  logic [22:0] out_q;

  always_ff @(posedge clk_i) begin
    in_q   <= {in_q[22:0], scan_i};
    out_q  <= {in_ready, out_valid, out_data, out_count};
    fold_o <= ^out_q;
  end

  stitch #(.SampleWidth(16)) u_stitch (
    .clk_i,
    .rst_ni,
    .in_valid_i (in_q[0]),
    .in_ready_o (in_ready),
    .in_data_i  (in_q[16:1]),
    .in_last_i  (in_q[17]),
    .in_count_i (in_q[22:18]),
    .out_valid_o(out_valid),
    .out_ready_i(in_q[23]),
    .out_data_o (out_data),
    .out_count_o(out_count)
  );

endmodule
