<?xml version="1.0" encoding="UTF-8"?>
<fmiModelDescription fmiVersion="3.0" modelName="NetworkDelay" instantiationToken="{db2b7168-518c-e47c-26fc-b32fd733b8e9}" description="Network channel for time-stamped packets: each packet is delayed by a whole number of samples (uniform on delayMin..delayMax, or from a trace) or lost; the newest arrival is delivered" version="0.1.0" generationTool="fmu-npc 0.1.0" variableNamingConvention="structured">
  <CoSimulation modelIdentifier="NetworkDelay" needsExecutionTool="false" canBeInstantiatedOnlyOncePerProcess="false" canGetAndSetFMUState="true" canSerializeFMUState="true" providesDirectionalDerivatives="false" providesAdjointDerivatives="false" providesPerElementDependencies="false" canHandleVariableCommunicationStepSize="false" maxOutputDerivativeOrder="0" providesIntermediateUpdate="false" mightReturnEarlyFromDoStep="false" canReturnEarlyAfterIntermediateUpdate="false" hasEventMode="false" providesEvaluateDiscreteStates="false"/>
  <UnitDefinitions>
    <Unit name="s">
      <BaseUnit s="1"/>
    </Unit>
  </UnitDefinitions>
  <TypeDefinitions>
    <Float64Type name="s" quantity="Time" unit="s"/>
  </TypeDefinitions>
  <LogCategories>
    <Category name="logEvents" description="Notable events of a step: packets ignored, fallback engaged or released"/>
    <Category name="logCalls" description="Every FMI function call"/>
    <Category name="logStatusWarning" description="Warnings (always reported, whatever the logging settings)"/>
    <Category name="logStatusError" description="Errors, each naming the function, the variable or parameter and the rule (always reported, whatever the logging settings)"/>
  </LogCategories>
  <DefaultExperiment startTime="0" stopTime="100" stepSize="1"/>
  <ModelVariables>
    <Float64 name="time" valueReference="79" description="Simulation time" causality="independent" variability="continuous" declaredType="s"/>
    <Float64 name="Ts" valueReference="0" description="Sample period: the FMU samples every Ts seconds after the start" causality="parameter" variability="fixed" declaredType="s" min="0" start="1"/>
    <Int32 name="delayMin" valueReference="1" description="Shortest delay in samples" causality="parameter" variability="fixed" min="0" max="10000" start="0"/>
    <Int32 name="delayMax" valueReference="2" description="Longest delay in samples" causality="parameter" variability="fixed" min="0" max="10000" start="0"/>
    <Float64 name="dropProbability" valueReference="3" description="Probability that a packet is lost" causality="parameter" variability="fixed" min="0" max="1" start="0"/>
    <Int32 name="seed" valueReference="4" description="Seed of the delays and losses" causality="parameter" variability="fixed" start="0"/>
    <String name="trace" valueReference="5" description="Delay trace file (one delay or &apos;drop&apos; per line, entry s mod L for stamp s); empty: uniform delays" causality="parameter" variability="fixed">
      <Start value=""/>
    </String>
    <Int32 name="in.stamp" valueReference="6" description="Stamp of the packet sent now (-1: none; a repeated stamp is not sent again)" causality="input" variability="discrete" start="-1"/>
    <Float64 name="in.x" valueReference="7" description="Packet value i" causality="input" variability="discrete" start="0 0 0 0 0 0 0 0 0 0 0 0 0 0 0 0 0 0 0 0 0 0 0 0 0 0 0 0 0 0 0 0 0">
      <Dimension start="33"/>
    </Float64>
    <Int32 name="out.stamp" valueReference="40" description="Stamp of the packet delivered last (-1: none yet)" causality="output" variability="discrete" initial="calculated"/>
    <Float64 name="out.x" valueReference="41" description="Delivered packet value i" causality="output" variability="discrete" initial="calculated">
      <Dimension start="33"/>
    </Float64>
    <Boolean name="out.arrived" valueReference="74" description="A packet was delivered at this sample" causality="output" variability="discrete" initial="calculated"/>
    <Int32 name="sent" valueReference="75" description="Packets sent so far" causality="output" variability="discrete" initial="calculated"/>
    <Int32 name="delivered" valueReference="76" description="Packets delivered so far" causality="output" variability="discrete" initial="calculated"/>
    <Int32 name="dropped" valueReference="77" description="Packets lost so far" causality="output" variability="discrete" initial="calculated"/>
    <Int32 name="superseded" valueReference="78" description="Packets that arrived with a newer one and were not delivered" causality="output" variability="discrete" initial="calculated"/>
  </ModelVariables>
  <ModelStructure>
    <Output valueReference="40" dependencies="6 7"/>
    <Output valueReference="41" dependencies="6 7"/>
    <Output valueReference="74" dependencies="6 7"/>
    <Output valueReference="75" dependencies="6 7"/>
    <Output valueReference="76" dependencies="6 7"/>
    <Output valueReference="77" dependencies="6 7"/>
    <Output valueReference="78" dependencies="6 7"/>
    <InitialUnknown valueReference="40" dependencies="0 1 2 3 4 5 6 7"/>
    <InitialUnknown valueReference="41" dependencies="0 1 2 3 4 5 6 7"/>
    <InitialUnknown valueReference="74" dependencies="0 1 2 3 4 5 6 7"/>
    <InitialUnknown valueReference="75" dependencies="0 1 2 3 4 5 6 7"/>
    <InitialUnknown valueReference="76" dependencies="0 1 2 3 4 5 6 7"/>
    <InitialUnknown valueReference="77" dependencies="0 1 2 3 4 5 6 7"/>
    <InitialUnknown valueReference="78" dependencies="0 1 2 3 4 5 6 7"/>
  </ModelStructure>
</fmiModelDescription>
