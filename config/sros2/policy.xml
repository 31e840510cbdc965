<?xml version="1.0" encoding="UTF-8"?>
<!-- SROS2 policy: only the controller publishes valve/command. (Not verified here: the
     package-index Fast DDS has no security plugins.) -->
<policy version="0.2.0" xmlns:xi="http://www.w3.org/2001/XInclude">
  <enclaves>
    <enclave path="/tensegrity/controller">
      <profiles>
        <profile ns="/tensegrity" node="controller">
          <topics publish="ALLOW">
            <topic>valve/command</topic>
            <topic>controller/state</topic>
            <topic>/diagnostics</topic>
            <topic>rosout</topic>
          </topics>
          <topics subscribe="ALLOW">
            <topic>demand</topic>
            <topic>muscle/sensors</topic>
            <topic>muscle/forces</topic>
          </topics>
        </profile>
      </profiles>
    </enclave>
  </enclaves>
</policy>
