<?xml version="1.0" encoding="UTF-8"?>
<fmiModelDescription fmiVersion="2.0" modelName="NetworkDelay" guid="{ab3f4beb-2195-f435-961a-94a2cdfd62e6}" description="Network channel for time-stamped packets: each packet is delayed by a whole number of samples (uniform on delayMin..delayMax, or from a trace) or lost; the newest arrival is delivered. Decoupled timing: no output depends on an input of the same communication point, so any master computes the same" version="0.1.0" generationTool="fmu-npc 0.1.0" variableNamingConvention="structured" numberOfEventIndicators="0">
  <CoSimulation modelIdentifier="NetworkDelay" needsExecutionTool="false" canHandleVariableCommunicationStepSize="false" canInterpolateInputs="false" maxOutputDerivativeOrder="0" canRunAsynchronuously="false" canBeInstantiatedOnlyOncePerProcess="false" canNotUseMemoryManagementFunctions="true" canGetAndSetFMUstate="true" canSerializeFMUstate="true" providesDirectionalDerivative="false"/>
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
    <ScalarVariable name="delayMin" valueReference="1" description="Shortest delay in samples" causality="parameter" variability="fixed">
      <Integer start="0" min="0" max="10000"/>
    </ScalarVariable>
    <ScalarVariable name="delayMax" valueReference="2" description="Longest delay in samples" causality="parameter" variability="fixed">
      <Integer start="0" min="0" max="10000"/>
    </ScalarVariable>
    <ScalarVariable name="dropProbability" valueReference="3" description="Probability that a packet is lost" causality="parameter" variability="fixed">
      <Real start="0" min="0" max="1"/>
    </ScalarVariable>
    <ScalarVariable name="seed" valueReference="4" description="Seed of the delays and losses" causality="parameter" variability="fixed">
      <Integer start="0"/>
    </ScalarVariable>
    <ScalarVariable name="trace" valueReference="5" description="Delay trace file (one delay or &apos;drop&apos; per line, entry s mod L for stamp s); empty: uniform delays" causality="parameter" variability="fixed">
      <String start=""/>
    </ScalarVariable>
    <ScalarVariable name="in.stamp" valueReference="6" description="Stamp of the packet sent now (-1: none; a repeated stamp is not sent again)" causality="input" variability="discrete">
      <Integer start="-1"/>
    </ScalarVariable>
    <ScalarVariable name="in.x[0]" valueReference="7" description="Packet value 0" causality="input" variability="discrete">
      <Real start="0"/>
    </ScalarVariable>
    <ScalarVariable name="in.x[1]" valueReference="8" description="Packet value 1" causality="input" variability="discrete">
      <Real start="0"/>
    </ScalarVariable>
    <ScalarVariable name="in.x[2]" valueReference="9" description="Packet value 2" causality="input" variability="discrete">
      <Real start="0"/>
    </ScalarVariable>
    <ScalarVariable name="in.x[3]" valueReference="10" description="Packet value 3" causality="input" variability="discrete">
      <Real start="0"/>
    </ScalarVariable>
    <ScalarVariable name="in.x[4]" valueReference="11" description="Packet value 4" causality="input" variability="discrete">
      <Real start="0"/>
    </ScalarVariable>
    <ScalarVariable name="in.x[5]" valueReference="12" description="Packet value 5" causality="input" variability="discrete">
      <Real start="0"/>
    </ScalarVariable>
    <ScalarVariable name="in.x[6]" valueReference="13" description="Packet value 6" causality="input" variability="discrete">
      <Real start="0"/>
    </ScalarVariable>
    <ScalarVariable name="in.x[7]" valueReference="14" description="Packet value 7" causality="input" variability="discrete">
      <Real start="0"/>
    </ScalarVariable>
    <ScalarVariable name="in.x[8]" valueReference="15" description="Packet value 8" causality="input" variability="discrete">
      <Real start="0"/>
    </ScalarVariable>
    <ScalarVariable name="in.x[9]" valueReference="16" description="Packet value 9" causality="input" variability="discrete">
      <Real start="0"/>
    </ScalarVariable>
    <ScalarVariable name="in.x[10]" valueReference="17" description="Packet value 10" causality="input" variability="discrete">
      <Real start="0"/>
    </ScalarVariable>
    <ScalarVariable name="in.x[11]" valueReference="18" description="Packet value 11" causality="input" variability="discrete">
      <Real start="0"/>
    </ScalarVariable>
    <ScalarVariable name="in.x[12]" valueReference="19" description="Packet value 12" causality="input" variability="discrete">
      <Real start="0"/>
    </ScalarVariable>
    <ScalarVariable name="in.x[13]" valueReference="20" description="Packet value 13" causality="input" variability="discrete">
      <Real start="0"/>
    </ScalarVariable>
    <ScalarVariable name="in.x[14]" valueReference="21" description="Packet value 14" causality="input" variability="discrete">
      <Real start="0"/>
    </ScalarVariable>
    <ScalarVariable name="in.x[15]" valueReference="22" description="Packet value 15" causality="input" variability="discrete">
      <Real start="0"/>
    </ScalarVariable>
    <ScalarVariable name="in.x[16]" valueReference="23" description="Packet value 16" causality="input" variability="discrete">
      <Real start="0"/>
    </ScalarVariable>
    <ScalarVariable name="in.x[17]" valueReference="24" description="Packet value 17" causality="input" variability="discrete">
      <Real start="0"/>
    </ScalarVariable>
    <ScalarVariable name="in.x[18]" valueReference="25" description="Packet value 18" causality="input" variability="discrete">
      <Real start="0"/>
    </ScalarVariable>
    <ScalarVariable name="in.x[19]" valueReference="26" description="Packet value 19" causality="input" variability="discrete">
      <Real start="0"/>
    </ScalarVariable>
    <ScalarVariable name="in.x[20]" valueReference="27" description="Packet value 20" causality="input" variability="discrete">
      <Real start="0"/>
    </ScalarVariable>
    <ScalarVariable name="in.x[21]" valueReference="28" description="Packet value 21" causality="input" variability="discrete">
      <Real start="0"/>
    </ScalarVariable>
    <ScalarVariable name="in.x[22]" valueReference="29" description="Packet value 22" causality="input" variability="discrete">
      <Real start="0"/>
    </ScalarVariable>
    <ScalarVariable name="in.x[23]" valueReference="30" description="Packet value 23" causality="input" variability="discrete">
      <Real start="0"/>
    </ScalarVariable>
    <ScalarVariable name="in.x[24]" valueReference="31" description="Packet value 24" causality="input" variability="discrete">
      <Real start="0"/>
    </ScalarVariable>
    <ScalarVariable name="in.x[25]" valueReference="32" description="Packet value 25" causality="input" variability="discrete">
      <Real start="0"/>
    </ScalarVariable>
    <ScalarVariable name="in.x[26]" valueReference="33" description="Packet value 26" causality="input" variability="discrete">
      <Real start="0"/>
    </ScalarVariable>
    <ScalarVariable name="in.x[27]" valueReference="34" description="Packet value 27" causality="input" variability="discrete">
      <Real start="0"/>
    </ScalarVariable>
    <ScalarVariable name="in.x[28]" valueReference="35" description="Packet value 28" causality="input" variability="discrete">
      <Real start="0"/>
    </ScalarVariable>
    <ScalarVariable name="in.x[29]" valueReference="36" description="Packet value 29" causality="input" variability="discrete">
      <Real start="0"/>
    </ScalarVariable>
    <ScalarVariable name="in.x[30]" valueReference="37" description="Packet value 30" causality="input" variability="discrete">
      <Real start="0"/>
    </ScalarVariable>
    <ScalarVariable name="in.x[31]" valueReference="38" description="Packet value 31" causality="input" variability="discrete">
      <Real start="0"/>
    </ScalarVariable>
    <ScalarVariable name="in.x[32]" valueReference="39" description="Packet value 32" causality="input" variability="discrete">
      <Real start="0"/>
    </ScalarVariable>
    <ScalarVariable name="out.stamp" valueReference="40" description="Stamp of the packet delivered last (-1: none yet)" causality="output" variability="discrete" initial="calculated">
      <Integer/>
    </ScalarVariable>
    <ScalarVariable name="out.x[0]" valueReference="41" description="Delivered packet value 0" causality="output" variability="discrete" initial="calculated">
      <Real/>
    </ScalarVariable>
    <ScalarVariable name="out.x[1]" valueReference="42" description="Delivered packet value 1" causality="output" variability="discrete" initial="calculated">
      <Real/>
    </ScalarVariable>
    <ScalarVariable name="out.x[2]" valueReference="43" description="Delivered packet value 2" causality="output" variability="discrete" initial="calculated">
      <Real/>
    </ScalarVariable>
    <ScalarVariable name="out.x[3]" valueReference="44" description="Delivered packet value 3" causality="output" variability="discrete" initial="calculated">
      <Real/>
    </ScalarVariable>
    <ScalarVariable name="out.x[4]" valueReference="45" description="Delivered packet value 4" causality="output" variability="discrete" initial="calculated">
      <Real/>
    </ScalarVariable>
    <ScalarVariable name="out.x[5]" valueReference="46" description="Delivered packet value 5" causality="output" variability="discrete" initial="calculated">
      <Real/>
    </ScalarVariable>
    <ScalarVariable name="out.x[6]" valueReference="47" description="Delivered packet value 6" causality="output" variability="discrete" initial="calculated">
      <Real/>
    </ScalarVariable>
    <ScalarVariable name="out.x[7]" valueReference="48" description="Delivered packet value 7" causality="output" variability="discrete" initial="calculated">
      <Real/>
    </ScalarVariable>
    <ScalarVariable name="out.x[8]" valueReference="49" description="Delivered packet value 8" causality="output" variability="discrete" initial="calculated">
      <Real/>
    </ScalarVariable>
    <ScalarVariable name="out.x[9]" valueReference="50" description="Delivered packet value 9" causality="output" variability="discrete" initial="calculated">
      <Real/>
    </ScalarVariable>
    <ScalarVariable name="out.x[10]" valueReference="51" description="Delivered packet value 10" causality="output" variability="discrete" initial="calculated">
      <Real/>
    </ScalarVariable>
    <ScalarVariable name="out.x[11]" valueReference="52" description="Delivered packet value 11" causality="output" variability="discrete" initial="calculated">
      <Real/>
    </ScalarVariable>
    <ScalarVariable name="out.x[12]" valueReference="53" description="Delivered packet value 12" causality="output" variability="discrete" initial="calculated">
      <Real/>
    </ScalarVariable>
    <ScalarVariable name="out.x[13]" valueReference="54" description="Delivered packet value 13" causality="output" variability="discrete" initial="calculated">
      <Real/>
    </ScalarVariable>
    <ScalarVariable name="out.x[14]" valueReference="55" description="Delivered packet value 14" causality="output" variability="discrete" initial="calculated">
      <Real/>
    </ScalarVariable>
    <ScalarVariable name="out.x[15]" valueReference="56" description="Delivered packet value 15" causality="output" variability="discrete" initial="calculated">
      <Real/>
    </ScalarVariable>
    <ScalarVariable name="out.x[16]" valueReference="57" description="Delivered packet value 16" causality="output" variability="discrete" initial="calculated">
      <Real/>
    </ScalarVariable>
    <ScalarVariable name="out.x[17]" valueReference="58" description="Delivered packet value 17" causality="output" variability="discrete" initial="calculated">
      <Real/>
    </ScalarVariable>
    <ScalarVariable name="out.x[18]" valueReference="59" description="Delivered packet value 18" causality="output" variability="discrete" initial="calculated">
      <Real/>
    </ScalarVariable>
    <ScalarVariable name="out.x[19]" valueReference="60" description="Delivered packet value 19" causality="output" variability="discrete" initial="calculated">
      <Real/>
    </ScalarVariable>
    <ScalarVariable name="out.x[20]" valueReference="61" description="Delivered packet value 20" causality="output" variability="discrete" initial="calculated">
      <Real/>
    </ScalarVariable>
    <ScalarVariable name="out.x[21]" valueReference="62" description="Delivered packet value 21" causality="output" variability="discrete" initial="calculated">
      <Real/>
    </ScalarVariable>
    <ScalarVariable name="out.x[22]" valueReference="63" description="Delivered packet value 22" causality="output" variability="discrete" initial="calculated">
      <Real/>
    </ScalarVariable>
    <ScalarVariable name="out.x[23]" valueReference="64" description="Delivered packet value 23" causality="output" variability="discrete" initial="calculated">
      <Real/>
    </ScalarVariable>
    <ScalarVariable name="out.x[24]" valueReference="65" description="Delivered packet value 24" causality="output" variability="discrete" initial="calculated">
      <Real/>
    </ScalarVariable>
    <ScalarVariable name="out.x[25]" valueReference="66" description="Delivered packet value 25" causality="output" variability="discrete" initial="calculated">
      <Real/>
    </ScalarVariable>
    <ScalarVariable name="out.x[26]" valueReference="67" description="Delivered packet value 26" causality="output" variability="discrete" initial="calculated">
      <Real/>
    </ScalarVariable>
    <ScalarVariable name="out.x[27]" valueReference="68" description="Delivered packet value 27" causality="output" variability="discrete" initial="calculated">
      <Real/>
    </ScalarVariable>
    <ScalarVariable name="out.x[28]" valueReference="69" description="Delivered packet value 28" causality="output" variability="discrete" initial="calculated">
      <Real/>
    </ScalarVariable>
    <ScalarVariable name="out.x[29]" valueReference="70" description="Delivered packet value 29" causality="output" variability="discrete" initial="calculated">
      <Real/>
    </ScalarVariable>
    <ScalarVariable name="out.x[30]" valueReference="71" description="Delivered packet value 30" causality="output" variability="discrete" initial="calculated">
      <Real/>
    </ScalarVariable>
    <ScalarVariable name="out.x[31]" valueReference="72" description="Delivered packet value 31" causality="output" variability="discrete" initial="calculated">
      <Real/>
    </ScalarVariable>
    <ScalarVariable name="out.x[32]" valueReference="73" description="Delivered packet value 32" causality="output" variability="discrete" initial="calculated">
      <Real/>
    </ScalarVariable>
    <ScalarVariable name="out.arrived" valueReference="74" description="A packet was delivered at this sample" causality="output" variability="discrete" initial="calculated">
      <Boolean/>
    </ScalarVariable>
    <ScalarVariable name="sent" valueReference="75" description="Packets sent so far" causality="output" variability="discrete" initial="calculated">
      <Integer/>
    </ScalarVariable>
    <ScalarVariable name="delivered" valueReference="76" description="Packets delivered so far" causality="output" variability="discrete" initial="calculated">
      <Integer/>
    </ScalarVariable>
    <ScalarVariable name="dropped" valueReference="77" description="Packets lost so far" causality="output" variability="discrete" initial="calculated">
      <Integer/>
    </ScalarVariable>
    <ScalarVariable name="superseded" valueReference="78" description="Packets that arrived with a newer one and were not delivered" causality="output" variability="discrete" initial="calculated">
      <Integer/>
    </ScalarVariable>
  </ModelVariables>
  <ModelStructure>
    <Outputs>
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
      <Unknown index="52" dependencies=""/>
      <Unknown index="53" dependencies=""/>
      <Unknown index="54" dependencies=""/>
      <Unknown index="55" dependencies=""/>
      <Unknown index="56" dependencies=""/>
      <Unknown index="57" dependencies=""/>
      <Unknown index="58" dependencies=""/>
      <Unknown index="59" dependencies=""/>
      <Unknown index="60" dependencies=""/>
      <Unknown index="61" dependencies=""/>
      <Unknown index="62" dependencies=""/>
      <Unknown index="63" dependencies=""/>
      <Unknown index="64" dependencies=""/>
      <Unknown index="65" dependencies=""/>
      <Unknown index="66" dependencies=""/>
      <Unknown index="67" dependencies=""/>
      <Unknown index="68" dependencies=""/>
      <Unknown index="69" dependencies=""/>
      <Unknown index="70" dependencies=""/>
      <Unknown index="71" dependencies=""/>
      <Unknown index="72" dependencies=""/>
      <Unknown index="73" dependencies=""/>
      <Unknown index="74" dependencies=""/>
      <Unknown index="75" dependencies=""/>
      <Unknown index="76" dependencies=""/>
      <Unknown index="77" dependencies=""/>
      <Unknown index="78" dependencies=""/>
      <Unknown index="79" dependencies=""/>
    </Outputs>
    <InitialUnknowns>
      <Unknown index="41" dependencies="1 2 3 4 5 6"/>
      <Unknown index="42" dependencies="1 2 3 4 5 6"/>
      <Unknown index="43" dependencies="1 2 3 4 5 6"/>
      <Unknown index="44" dependencies="1 2 3 4 5 6"/>
      <Unknown index="45" dependencies="1 2 3 4 5 6"/>
      <Unknown index="46" dependencies="1 2 3 4 5 6"/>
      <Unknown index="47" dependencies="1 2 3 4 5 6"/>
      <Unknown index="48" dependencies="1 2 3 4 5 6"/>
      <Unknown index="49" dependencies="1 2 3 4 5 6"/>
      <Unknown index="50" dependencies="1 2 3 4 5 6"/>
      <Unknown index="51" dependencies="1 2 3 4 5 6"/>
      <Unknown index="52" dependencies="1 2 3 4 5 6"/>
      <Unknown index="53" dependencies="1 2 3 4 5 6"/>
      <Unknown index="54" dependencies="1 2 3 4 5 6"/>
      <Unknown index="55" dependencies="1 2 3 4 5 6"/>
      <Unknown index="56" dependencies="1 2 3 4 5 6"/>
      <Unknown index="57" dependencies="1 2 3 4 5 6"/>
      <Unknown index="58" dependencies="1 2 3 4 5 6"/>
      <Unknown index="59" dependencies="1 2 3 4 5 6"/>
      <Unknown index="60" dependencies="1 2 3 4 5 6"/>
      <Unknown index="61" dependencies="1 2 3 4 5 6"/>
      <Unknown index="62" dependencies="1 2 3 4 5 6"/>
      <Unknown index="63" dependencies="1 2 3 4 5 6"/>
      <Unknown index="64" dependencies="1 2 3 4 5 6"/>
      <Unknown index="65" dependencies="1 2 3 4 5 6"/>
      <Unknown index="66" dependencies="1 2 3 4 5 6"/>
      <Unknown index="67" dependencies="1 2 3 4 5 6"/>
      <Unknown index="68" dependencies="1 2 3 4 5 6"/>
      <Unknown index="69" dependencies="1 2 3 4 5 6"/>
      <Unknown index="70" dependencies="1 2 3 4 5 6"/>
      <Unknown index="71" dependencies="1 2 3 4 5 6"/>
      <Unknown index="72" dependencies="1 2 3 4 5 6"/>
      <Unknown index="73" dependencies="1 2 3 4 5 6"/>
      <Unknown index="74" dependencies="1 2 3 4 5 6"/>
      <Unknown index="75" dependencies="1 2 3 4 5 6"/>
      <Unknown index="76" dependencies="1 2 3 4 5 6"/>
      <Unknown index="77" dependencies="1 2 3 4 5 6"/>
      <Unknown index="78" dependencies="1 2 3 4 5 6"/>
      <Unknown index="79" dependencies="1 2 3 4 5 6"/>
    </InitialUnknowns>
  </ModelStructure>
</fmiModelDescription>
