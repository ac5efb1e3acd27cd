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
  logic [25:0] out_q;

  // The engine's ports, by name (both forms have the same).
  logic [1:0]  filter_i;
  logic [4:0]  bit_depth_i;
  logic [6:0]  len_i;
  logic        in_valid_i, in_ready_o, out_valid_o, out_ready_i;
  logic [23:0] in_data_i, out_data_o;
  assign filter_i    = in_q[1:0];
  assign bit_depth_i = in_q[6:2];
  assign len_i       = in_q[13:7];
  assign in_valid_i  = in_q[14];
  assign in_data_i   = in_q[38:15];
  assign out_ready_i = in_q[0] ^ in_q[38];

  always_ff @(posedge clk_i) begin
    in_q   <= {in_q[37:0], scan_i};
    out_q  <= {in_ready_o, out_valid_o, out_data_o};
    fold_o <= ^out_q;
  end

  if (Serial) begin : g_serial
    idwt_serial #(.DataWidth(24), .LenBits(7)) u_idwt (.*);
  end else begin : g_fast
    idwt #(.DataWidth(24), .LenBits(7)) u_idwt (.*);
  end

endmodule
