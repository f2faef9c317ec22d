<?xml version="1.0" encoding="utf-8"?>
<!--
  Output directive (pullup-jsb): stream the flight to FlightGear's native FDM socket on this
  machine, UDP 127.0.0.1:5500 at 60 Hz, so that FlightGear (started first with fdm=null and
  native-fdm=socket,in,60,,5500,udp) draws what JSBSim flies. Use it with the jsbsim program's
  logdirectivefile option or from a script; README.md (Output directives) has the commands.
  Kept outside the model file, like csv.xml.
-->
<output name="127.0.0.1" type="FLIGHTGEAR" protocol="UDP" port="5500" rate="60"/>
