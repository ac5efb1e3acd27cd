// Place-and-route top of the board (scripts/hardware.sh): rtl/gv_board.sv with its quad SPI data
// lines as the bidirectional pins they are on the board (the target drives them after the dummy
// byte of a read). Pins are left to nextpnr (--pcf-allow-unconstrained) until a board's pin
// constraints are added.
module gv_board_pnr (
  input  logic       clk_i,
  input  logic       rst_ni,
  input  logic       spi_sck_i,
  input  logic       spi_csn_i,
  inout  wire  [3:0] spi_io,
  output logic       irq_o
);

  logic [3:0] sdo;
  logic       sdo_oe;
  gv_board #(.Lanes(4)) u_board (
    .clk_i, .rst_ni,
    .sck_i(spi_sck_i), .csn_i(spi_csn_i), .sdi_i(spi_io), .sdo_o(sdo), .sdo_oe_o(sdo_oe),
    .irq_o
  );
  assign spi_io = sdo_oe ? sdo : 4'bzzzz;

endmodule
