<?xml version="1.0" encoding="UTF-8"?>
<fmiModelDescription fmiVersion="2.0" modelName="NpcCompensator" guid="{b7ac1c36-2e8d-5cdc-2900-71374c4407bb}" description="Network delay compensator of networked predictive control (Liu et al., IFAC 2005): applies u(t|s) of the newest control packet s (eq. 23) and sends the measurement packet. Decoupled timing: no output depends on an input of the same communication point, so any master computes the same; anticipated outputs held for the whole sample" version="0.1.0" generationTool="fmu-npc 0.1.0" variableNamingConvention="structured" numberOfEventIndicators="0">
  <CoSimulation modelIdentifier="NpcCompensator" needsExecutionTool="false" canHandleVariableCommunicationStepSize="false" canInterpolateInputs="false" maxOutputDerivativeOrder="0" canRunAsynchronuously="false" canBeInstantiatedOnlyOncePerProcess="false" canNotUseMemoryManagementFunctions="true" canGetAndSetFMUstate="true" canSerializeFMUstate="true" providesDirectionalDerivative="false"/>
  <UnitDefinitions>
    <Unit name="s">
      <BaseUnit s="1"/>
    </Unit>
  </UnitDefinitions>
  <LogCategories>
    <Category name="logEvents" description="Notable events of a step: packets ignored, fallback engaged or released"/>
    <Category name="logCalls" description="Every FMI function call"/>
    <Category name="logStatusWarning" description="Warnings (always reported, whatever the logging settings)"/>
    <Category name="logStatusError" description="Errors, each naming the function, the variable or parameter and the rule (always reported, whatever the logging settings)"/>
  </LogCategories>
  <DefaultExperiment startTime="0" stopTime="100" stepSize="1"/>
  <ModelVariables>
    <ScalarVariable name="Ts" valueReference="0" description="Sample period: the FMU samples every Ts seconds after the start" causality="parameter" variability="fixed">
      <Real start="1" unit="s" min="0"/>
    </ScalarVariable>
    <ScalarVariable name="N" valueReference="1" description="Horizon of the control packets: u[0..N] hold predictions" causality="parameter" variability="fixed">
      <Integer start="25" min="0" max="32"/>
    </ScalarVariable>
    <ScalarVariable name="uDefault" valueReference="2" description="Control applied by fallback 2, and before any packet" causality="parameter" variability="fixed">
      <Real start="0"/>
    </ScalarVariable>
    <ScalarVariable name="fallback" valueReference="3" description="When no prediction covers t: 0 hold the last u, 1 the packet&apos;s u[N], 2 uDefault" causality="parameter" variability="fixed">
      <Integer start="0" min="0" max="2"/>
    </ScalarVariable>
    <ScalarVariable name="ctrl.stamp" valueReference="4" description="Stamp s of the newest control packet received (-1: none)" causality="input" variability="discrete">
      <Integer start="-1"/>
    </ScalarVariable>
    <ScalarVariable name="ctrl.u[0]" valueReference="5" description="Control prediction u(s+0|s)" causality="input" variability="discrete">
      <Real start="0"/>
    </ScalarVariable>
    <ScalarVariable name="ctrl.u[1]" valueReference="6" description="Control prediction u(s+1|s)" causality="input" variability="discrete">
      <Real start="0"/>
    </ScalarVariable>
    <ScalarVariable name="ctrl.u[2]" valueReference="7" description="Control prediction u(s+2|s)" causality="input" variability="discrete">
      <Real start="0"/>
    </ScalarVariable>
    <ScalarVariable name="ctrl.u[3]" valueReference="8" description="Control prediction u(s+3|s)" causality="input" variability="discrete">
      <Real start="0"/>
    </ScalarVariable>
    <ScalarVariable name="ctrl.u[4]" valueReference="9" description="Control prediction u(s+4|s)" causality="input" variability="discrete">
      <Real start="0"/>
    </ScalarVariable>
    <ScalarVariable name="ctrl.u[5]" valueReference="10" description="Control prediction u(s+5|s)" causality="input" variability="discrete">
      <Real start="0"/>
    </ScalarVariable>
    <ScalarVariable name="ctrl.u[6]" valueReference="11" description="Control prediction u(s+6|s)" causality="input" variability="discrete">
      <Real start="0"/>
    </ScalarVariable>
    <ScalarVariable name="ctrl.u[7]" valueReference="12" description="Control prediction u(s+7|s)" causality="input" variability="discrete">
      <Real start="0"/>
    </ScalarVariable>
    <ScalarVariable name="ctrl.u[8]" valueReference="13" description="Control prediction u(s+8|s)" causality="input" variability="discrete">
      <Real start="0"/>
    </ScalarVariable>
    <ScalarVariable name="ctrl.u[9]" valueReference="14" description="Control prediction u(s+9|s)" causality="input" variability="discrete">
      <Real start="0"/>
    </ScalarVariable>
    <ScalarVariable name="ctrl.u[10]" valueReference="15" description="Control prediction u(s+10|s)" causality="input" variability="discrete">
      <Real start="0"/>
    </ScalarVariable>
    <ScalarVariable name="ctrl.u[11]" valueReference="16" description="Control prediction u(s+11|s)" causality="input" variability="discrete">
      <Real start="0"/>
    </ScalarVariable>
    <ScalarVariable name="ctrl.u[12]" valueReference="17" description="Control prediction u(s+12|s)" causality="input" variability="discrete">
      <Real start="0"/>
    </ScalarVariable>
    <ScalarVariable name="ctrl.u[13]" valueReference="18" description="Control prediction u(s+13|s)" causality="input" variability="discrete">
      <Real start="0"/>
    </ScalarVariable>
    <ScalarVariable name="ctrl.u[14]" valueReference="19" description="Control prediction u(s+14|s)" causality="input" variability="discrete">
      <Real start="0"/>
    </ScalarVariable>
    <ScalarVariable name="ctrl.u[15]" valueReference="20" description="Control prediction u(s+15|s)" causality="input" variability="discrete">
      <Real start="0"/>
    </ScalarVariable>
    <ScalarVariable name="ctrl.u[16]" valueReference="21" description="Control prediction u(s+16|s)" causality="input" variability="discrete">
      <Real start="0"/>
    </ScalarVariable>
    <ScalarVariable name="ctrl.u[17]" valueReference="22" description="Control prediction u(s+17|s)" causality="input" variability="discrete">
      <Real start="0"/>
    </ScalarVariable>
    <ScalarVariable name="ctrl.u[18]" valueReference="23" description="Control prediction u(s+18|s)" causality="input" variability="discrete">
      <Real start="0"/>
    </ScalarVariable>
    <ScalarVariable name="ctrl.u[19]" valueReference="24" description="Control prediction u(s+19|s)" causality="input" variability="discrete">
      <Real start="0"/>
    </ScalarVariable>
    <ScalarVariable name="ctrl.u[20]" valueReference="25" description="Control prediction u(s+20|s)" causality="input" variability="discrete">
      <Real start="0"/>
    </ScalarVariable>
    <ScalarVariable name="ctrl.u[21]" valueReference="26" description="Control prediction u(s+21|s)" causality="input" variability="discrete">
      <Real start="0"/>
    </ScalarVariable>
    <ScalarVariable name="ctrl.u[22]" valueReference="27" description="Control prediction u(s+22|s)" causality="input" variability="discrete">
      <Real start="0"/>
    </ScalarVariable>
    <ScalarVariable name="ctrl.u[23]" valueReference="28" description="Control prediction u(s+23|s)" causality="input" variability="discrete">
      <Real start="0"/>
    </ScalarVariable>
    <ScalarVariable name="ctrl.u[24]" valueReference="29" description="Control prediction u(s+24|s)" causality="input" variability="discrete">
      <Real start="0"/>
    </ScalarVariable>
    <ScalarVariable name="ctrl.u[25]" valueReference="30" description="Control prediction u(s+25|s)" causality="input" variability="discrete">
      <Real start="0"/>
    </ScalarVariable>
    <ScalarVariable name="ctrl.u[26]" valueReference="31" description="Control prediction u(s+26|s)" causality="input" variability="discrete">
      <Real start="0"/>
    </ScalarVariable>
    <ScalarVariable name="ctrl.u[27]" valueReference="32" description="Control prediction u(s+27|s)" causality="input" variability="discrete">
      <Real start="0"/>
    </ScalarVariable>
    <ScalarVariable name="ctrl.u[28]" valueReference="33" description="Control prediction u(s+28|s)" causality="input" variability="discrete">
      <Real start="0"/>
    </ScalarVariable>
    <ScalarVariable name="ctrl.u[29]" valueReference="34" description="Control prediction u(s+29|s)" causality="input" variability="discrete">
      <Real start="0"/>
    </ScalarVariable>
    <ScalarVariable name="ctrl.u[30]" valueReference="35" description="Control prediction u(s+30|s)" causality="input" variability="discrete">
      <Real start="0"/>
    </ScalarVariable>
    <ScalarVariable name="ctrl.u[31]" valueReference="36" description="Control prediction u(s+31|s)" causality="input" variability="discrete">
      <Real start="0"/>
    </ScalarVariable>
    <ScalarVariable name="ctrl.u[32]" valueReference="37" description="Control prediction u(s+32|s)" causality="input" variability="discrete">
      <Real start="0"/>
    </ScalarVariable>
    <ScalarVariable name="y" valueReference="38" description="Plant output y(t)" causality="input" variability="discrete">
      <Real start="0"/>
    </ScalarVariable>
    <ScalarVariable name="u" valueReference="39" description="Control applied: u(t|s) of the buffered packet, or the fallback" causality="output" variability="discrete" initial="calculated">
      <Real/>
    </ScalarVariable>
    <ScalarVariable name="age" valueReference="40" description="t - s of the buffered packet (-1: none)" causality="output" variability="discrete" initial="calculated">
      <Integer/>
    </ScalarVariable>
    <ScalarVariable name="starved" valueReference="41" description="No packet yet, or the buffered one is older than N: the fallback is in use" causality="output" variability="discrete" initial="calculated">
      <Boolean/>
    </ScalarVariable>
    <ScalarVariable name="meas.stamp" valueReference="42" description="Stamp of the measurement packet: the current sample t" causality="output" variability="discrete" initial="calculated">
      <Integer/>
    </ScalarVariable>
    <ScalarVariable name="meas.y[0]" valueReference="43" description="Measurement y(t-0) (0 before the start)" causality="output" variability="discrete" initial="calculated">
      <Real/>
    </ScalarVariable>
    <ScalarVariable name="meas.y[1]" valueReference="44" description="Measurement y(t-1) (0 before the start)" causality="output" variability="discrete" initial="calculated">
      <Real/>
    </ScalarVariable>
    <ScalarVariable name="meas.y[2]" valueReference="45" description="Measurement y(t-2) (0 before the start)" causality="output" variability="discrete" initial="calculated">
      <Real/>
    </ScalarVariable>
    <ScalarVariable name="meas.y[3]" valueReference="46" description="Measurement y(t-3) (0 before the start)" causality="output" variability="discrete" initial="calculated">
      <Real/>
    </ScalarVariable>
    <ScalarVariable name="meas.y[4]" valueReference="47" description="Measurement y(t-4) (0 before the start)" causality="output" variability="discrete" initial="calculated">
      <Real/>
    </ScalarVariable>
    <ScalarVariable name="meas.y[5]" valueReference="48" description="Measurement y(t-5) (0 before the start)" causality="output" variability="discrete" initial="calculated">
      <Real/>
    </ScalarVariable>
    <ScalarVariable name="meas.y[6]" valueReference="49" description="Measurement y(t-6) (0 before the start)" causality="output" variability="discrete" initial="calculated">
      <Real/>
    </ScalarVariable>
    <ScalarVariable name="meas.y[7]" valueReference="50" description="Measurement y(t-7) (0 before the start)" causality="output" variability="discrete" initial="calculated">
      <Real/>
    </ScalarVariable>
    <ScalarVariable name="compensate" valueReference="51" description="true: apply the prediction u(t|s) for now (eq. 23); false: the newest packet&apos;s u(s|s) whatever its age (plain networked control)" causality="parameter" variability="fixed">
      <Boolean start="true"/>
    </ScalarVariable>
  </ModelVariables>
  <ModelStructure>
    <Outputs>
      <Unknown index="40" dependencies=""/>
      <Unknown index="41" dependencies=""/>
      <Unknown index="42" dependencies=""/>
      <Unknown index="43" dependencies=""/>
      <Unknown index="44" dependencies=""/>
      <Unknown index="45" dependencies=""/>
      <Unknown index="46" dependencies=""/>
      <Unknown index="47" dependencies=""/>
      <Unknown index="48" dependencies=""/>
      <Unknown index="49" dependencies=""/>
      <Unknown index="50" dependencies=""/>
      <Unknown index="51" dependencies=""/>
    </Outputs>
    <InitialUnknowns>
      <Unknown index="40" dependencies="1 2 3 4 52"/>
      <Unknown index="41" dependencies="1 2 3 4 52"/>
      <Unknown index="42" dependencies="1 2 3 4 52"/>
      <Unknown index="43" dependencies="1 2 3 4 52"/>
      <Unknown index="44" dependencies="1 2 3 4 52"/>
      <Unknown index="45" dependencies="1 2 3 4 52"/>
      <Unknown index="46" dependencies="1 2 3 4 52"/>
      <Unknown index="47" dependencies="1 2 3 4 52"/>
      <Unknown index="48" dependencies="1 2 3 4 52"/>
      <Unknown index="49" dependencies="1 2 3 4 52"/>
      <Unknown index="50" dependencies="1 2 3 4 52"/>
      <Unknown index="51" dependencies="1 2 3 4 52"/>
    </InitialUnknowns>
  </ModelStructure>
</fmiModelDescription>
