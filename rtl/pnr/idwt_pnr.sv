// Place-and-route harness of kernel `idwt` for the iCE40 UP5K (scripts/hardware.sh), as
// stitch_pnr.sv: inputs from a shift register loaded through one pin, registered outputs folded
// into one pin. Lines up to 65 samples (the 65x65 configuration); Serial = 1 places the low-area
// form, rtl/idwt_serial.sv.
module idwt_pnr #(
  parameter bit Serial = 1'b0
) (
  input  logic clk_i,
  input  logic rst_ni,
  input  logic scan_i,
  output logic fold_o
);

  logic [38:0] in_q;
  logic        in_ready, out_valid;
  logic [23:0] out_data;
  logic [25:0] out_q;

  always_ff @(posedge clk_i) begin
    in_q   <= {in_q[37:0], scan_i};
    out_q  <= {in_ready, out_valid, out_data};
    fold_o <= ^out_q;
  end

  if (Serial) begin : g_serial
    idwt_serial #(.DataWidth(24), .LenBits(7)) u_idwt (
      .clk_i,
      .rst_ni,
      .filter_i   (in_q[1:0]),
      .bit_depth_i(in_q[6:2]),
      .len_i      (in_q[13:7]),
      .in_valid_i (in_q[14]),
      .in_ready_o (in_ready),
      .in_data_i  (in_q[38:15]),
      .out_valid_o(out_valid),
      .out_ready_i(in_q[0] ^ in_q[38]),
      .out_data_o (out_data)
    );
  end else begin : g_fast
    idwt #(.DataWidth(24), .LenBits(7)) u_idwt (
      .clk_i,
      .rst_ni,
      .filter_i   (in_q[1:0]),
      .bit_depth_i(in_q[6:2]),
      .len_i      (in_q[13:7]),
      .in_valid_i (in_q[14]),
      .in_ready_o (in_ready),
      .in_data_i  (in_q[38:15]),
      .out_valid_o(out_valid),
      .out_ready_i(in_q[0] ^ in_q[38]),
      .out_data_o (out_data)
    );
  end

endmodule
